//! N-body orbits as an [`OrbitHistory`]: the same spin solver that runs on the secular
//! models runs on these.
//!
//! # Method
//! The Wisdom-Holman simulation ([`Simulation`]) is stepped from the start of the run, and
//! also backward for a few blocks so that the filtered series covers t = 0. At every step the
//! heliocentric orbit of each planet is reduced to three quantities that vary smoothly on
//! secular time scales: the specific angular momentum vector `r x v`, the eccentricity
//! (Laplace-Runge-Lenz) vector `v x (r x v)/mu - r/|r|`, and the osculating semi-major axis.
//! Their means over consecutive blocks of length `block_yr` remove the short-period
//! (orbital and synodic) terms: a boxcar filter, whose response `sinc(f block_yr)` is below
//! 1/(pi f block_yr) at the orbital frequencies and `1 - (pi block_yr / P)^2 / 6` at a secular
//! period P (0.03% for P = 50 block_yr). The block means, rotated into the invariable plane of
//! the simulation (its exact barycentric angular momentum), give mean a, h, k, p, q at the
//! block centres. Between centres each quantity is a cubic Hermite interpolant whose node
//! derivatives come from the 5-point centred difference (4th-order accurate), so p, q and
//! dp/dt, dq/dt are smooth and accurate to O((block/P)^4) and O((block/P)^3).
//!
//! # Choosing the block
//! [`default_block_yr`]: ten times the longest synodic or orbital period among the planets,
//! but at most 1/50 of the shortest secular period (from Laplace-Lagrange), so the secular
//! signal passes untouched. For the solar system that is ~900 yr (limited by g6, s6 ~ 46 kyr;
//! it also averages the 883-yr Jupiter-Saturn great inequality); for Kepler-62 ~5 yr.
//!
//! # Sources
//! Wisdom & Holman (1991); Rein & Tamayo (2015); orbit averaging as in the secular-vs-N-body
//! comparisons of Laskar (1988, 1990) and the seed paper (Deitrick et al. 2018, Sect. 3).

use crate::elements::{cross, dot, norm, scale, sub, Rotation, Vec3};
use crate::error::{Error, Result};
use crate::nbody::lanes::{kernels_for_cpu, LaneIsa};
use crate::nbody::Simulation;
use crate::orbit::{OrbitHistory, OrbitSample};

/// Filtered, interpolated mean orbits of an N-body run (time: years from the start).
#[derive(Debug, Clone)]
pub struct NBodyHistory {
    /// Time of the first block centre, yr.
    c0: f64,
    /// Signed spacing of the block centres, yr (the direction of the run).
    step: f64,
    n_bodies: usize,
    /// data[body][component][node], components a, h, k, p, q.
    data: Vec<[Vec<f64>; 5]>,
}

/// Components stored per body.
const A: usize = 0;
const H: usize = 1;
const K: usize = 2;
const P: usize = 3;
const Q: usize = 4;

/// Blocks added before t = 0 and required beyond the last time asked for.
pub const PAD_BLOCKS: usize = 3;

/// Ten times the longest orbital or synodic period, capped at 1/50 of the shortest secular
/// period `secular_min_period_yr` (module documentation), yr.
pub fn default_block_yr(periods_yr: &[f64], secular_min_period_yr: f64) -> f64 {
    let mut longest = periods_yr.iter().copied().fold(0.0, f64::max);
    for i in 0..periods_yr.len() {
        for j in (i + 1)..periods_yr.len() {
            let f = (1.0 / periods_yr[i] - 1.0 / periods_yr[j]).abs();
            if f > 0.0 {
                longest = longest.max(1.0 / f);
            }
        }
    }
    (10.0 * longest).min(secular_min_period_yr / 50.0)
}

/// Planets per lane of the filter's per-step element work (one planet per SIMD lane, as in
/// [`crate::nbody::lanes`]).
const FL: usize = 8;

/// Per-step scratch of the filter: the planets' heliocentric states, `1 / mu` per lane
/// chunk, and the kernels this CPU runs.
struct StepScratch {
    r: Vec<Vec3>,
    v: Vec<Vec3>,
    inv_mu: Vec<[f64; FL]>,
    isa: LaneIsa,
}

impl StepScratch {
    /// For the planets of `sim`.
    fn for_simulation(sim: &Simulation) -> Self {
        let masses = sim.masses_msun();
        let gm: Vec<f64> = (1..masses.len())
            .map(|i| crate::constants::G_AU3_MSUN_YR2 * (masses[0] + masses[i]))
            .collect();
        StepScratch::new(&gm)
    }

    /// For planets with `gm_star_plus[i] = G (m_0 + m_{i+1})`.
    fn new(gm_star_plus: &[f64]) -> Self {
        let nb = gm_star_plus.len();
        let inv_mu = (0..nb.div_ceil(FL))
            .map(|c| std::array::from_fn(|l| gm_star_plus.get(c * FL + l).map_or(1.0, |m| 1.0 / m)))
            .collect();
        StepScratch {
            r: vec![[0.0; 3]; nb],
            v: vec![[0.0; 3]; nb],
            inv_mu,
            isa: kernels_for_cpu(),
        }
    }
}

/// Sums over one block of the per-step `r x v` (3), eccentricity vector (3) and `a`, per
/// chunk of [`FL`] planets: `sums[c][k][l]` for planet `c FL + l + 1`.
#[derive(Clone)]
struct Block {
    sums: Vec<[[f64; FL]; 7]>,
    nb: usize,
    n: usize,
}

impl Block {
    fn new(nb: usize) -> Self {
        Block {
            sums: vec![[[0.0; FL]; 7]; nb.div_ceil(FL)],
            nb,
            n: 0,
        }
    }

    /// Adds the current step's osculating heliocentric vectors of every planet.
    fn add(&mut self, sim: &mut Simulation, sc: &mut StepScratch) {
        sim.raw_heliocentric(&mut sc.r, &mut sc.v);
        for (c, sums) in self.sums.iter_mut().enumerate() {
            // Unused lanes: a unit circular orbit about mu = 1 (finite, ignored).
            let mut x = [[0.0; FL]; 3];
            let mut u = [[0.0; FL]; 3];
            x[0] = [1.0; FL];
            u[1] = [1.0; FL];
            for l in 0..FL.min(self.nb - c * FL) {
                let (r, v) = (sc.r[c * FL + l], sc.v[c * FL + l]);
                for k in 0..3 {
                    x[k][l] = r[k];
                    u[k][l] = v[k];
                }
            }
            accumulate(sc.isa, &x, &u, &sc.inv_mu[c], sums);
        }
        self.n += 1;
    }

    /// Mean (a, h, k, p, q) per body, in the frame of `rot`.
    fn mean(&self, rot: &Rotation) -> Vec<[f64; 5]> {
        let w = 1.0 / self.n as f64;
        (0..self.nb)
            .map(|i| {
                let s = &self.sums[i / FL];
                let l = i % FL;
                let h = [s[0][l] * w, s[1][l] * w, s[2][l] * w];
                let e = [s[3][l] * w, s[4][l] * w, s[5][l] * w];
                mean_elements(rot.apply(h), rot.apply(e), s[6][l] * w)
            })
            .collect()
    }
}

/// [`accumulate_body`] compiled for the best instruction set of this CPU.
#[inline]
fn accumulate(
    isa: LaneIsa,
    x: &[[f64; FL]; 3],
    u: &[[f64; FL]; 3],
    inv_mu: &[f64; FL],
    s: &mut [[f64; FL]; 7],
) {
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn avx512(
        x: &[[f64; FL]; 3],
        u: &[[f64; FL]; 3],
        im: &[f64; FL],
        s: &mut [[f64; FL]; 7],
    ) {
        accumulate_body(x, u, im, s)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn avx2(x: &[[f64; FL]; 3], u: &[[f64; FL]; 3], im: &[f64; FL], s: &mut [[f64; FL]; 7]) {
        accumulate_body(x, u, im, s)
    }
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa` comes from `kernels_for_cpu`, which checked this CPU.
        LaneIsa::Avx512 => unsafe { avx512(x, u, inv_mu, s) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        LaneIsa::Avx2 => unsafe { avx2(x, u, inv_mu, s) },
        _ => accumulate_body(x, u, inv_mu, s),
    }
}

/// Adds, lane by lane, `h = r x v`, the eccentricity vector `v x h / mu - r / |r|` and
/// `a = 1 / (2 / |r| - v^2 / mu)` to the sums (the same expressions as [`mean_elements`]'s
/// inputs in [`NBodyHistory::run`]'s osculating records). No branches: the compiler
/// vectorises it across the lanes.
#[inline(always)]
fn accumulate_body(
    x: &[[f64; FL]; 3],
    u: &[[f64; FL]; 3],
    inv_mu: &[f64; FL],
    s: &mut [[f64; FL]; 7],
) {
    for l in 0..FL {
        let (rx, ry, rz) = (x[0][l], x[1][l], x[2][l]);
        let (vx, vy, vz) = (u[0][l], u[1][l], u[2][l]);
        let rn = (rx * rx + ry * ry + rz * rz).sqrt();
        let inv_r = 1.0 / rn;
        let im = inv_mu[l];
        let hx = ry * vz - rz * vy;
        let hy = rz * vx - rx * vz;
        let hz = rx * vy - ry * vx;
        let cx = vy * hz - vz * hy;
        let cy = vz * hx - vx * hz;
        let cz = vx * hy - vy * hx;
        let inv_a = 2.0 * inv_r - (vx * vx + vy * vy + vz * vz) * im;
        s[0][l] += hx;
        s[1][l] += hy;
        s[2][l] += hz;
        s[3][l] += cx * im - rx * inv_r;
        s[4][l] += cy * im - ry * inv_r;
        s[5][l] += cz * im - rz * inv_r;
        s[6][l] += 1.0 / inv_a;
    }
}

/// (a, h, k, p, q) from an angular momentum vector, an eccentricity vector and a. Uses
/// `p = n_x / sqrt(2 (1 + n_z))`, `q = -n_y / sqrt(2 (1 + n_z))` (= sin(i/2) (sin, cos) Omega)
/// and `k + i h = e^{i Omega} (e.N + i e.M)` with N the node and M = n x N: no singularity
/// at i = 0.
pub fn mean_elements(hvec: Vec3, evec: Vec3, a: f64) -> [f64; 5] {
    let n = scale(hvec, 1.0 / norm(hvec));
    let d = (2.0 * (1.0 + n[2])).sqrt();
    let p = n[0] / d;
    let q = -n[1] / d;
    let sin_i = n[0].hypot(n[1]);
    let (co, so) = if sin_i > 1e-300 {
        (-n[1] / sin_i, n[0] / sin_i)
    } else {
        (1.0, 0.0)
    };
    let node = [co, so, 0.0];
    let m = cross(n, node);
    let (en, em) = (dot(evec, node), dot(evec, m));
    // (co + i so) (en + i em)
    let k = co * en - so * em;
    let h = so * en + co * em;
    [a, h, k, p, q]
}

/// What an N-body run produced besides the history.
#[derive(Debug)]
pub struct NBodyRunInfo {
    /// Largest |E - E0| / |E0| seen at the checks (energy includes the GR potential).
    pub energy_rel_error_max: f64,
    /// Osculating heliocentric (a, h, k, p, q) per body at the step nearest each requested
    /// output time (run frame), with that step's time.
    pub osculating: Vec<(f64, Vec<[f64; 5]>)>,
    /// Steps taken (forward and backward).
    pub steps: u64,
    /// The rotation applied (simulation frame -> invariable plane of the simulation).
    pub rotation: Rotation,
    /// Why the run stopped early, if it did; the history then ends before `years`.
    pub stop: Option<Error>,
    /// Last time (yr from the start) the history can be sampled at.
    pub t_last_yr: f64,
}

impl NBodyHistory {
    /// Runs `sim` (at t = 0, synchronised) for `years` (signed), filters it with blocks of
    /// `block_yr`, and returns the history with the run's diagnostics. Osculating elements
    /// are recorded at `output_times` (and the energy is checked there). `progress(f)` is
    /// called with the fraction done. A close encounter or an unbound planet ends the run
    /// early: the error is in [`NBodyRunInfo::stop`] and the history ends before it.
    pub fn run(
        sim: Simulation,
        years: f64,
        block_yr: f64,
        output_times: &[f64],
        rotate_to_invariable: bool,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(NBodyHistory, NBodyRunInfo)> {
        check_span(block_yr, years)?;
        let dir = years.signum();
        let dt = sim.dt_yr().abs();
        let steps_per_block = ((block_yr / dt).round() as u64).max(1);
        let w = steps_per_block as f64 * dt;
        let nb = sim.n_bodies() - 1;
        let mut scratch = StepScratch::for_simulation(&sim);
        let e0 = sim.energy();
        let rotation = if rotate_to_invariable {
            Rotation::to_plane_normal(sim.angular_momentum())
        } else {
            Rotation::IDENTITY
        };
        let mut steps = 0u64;
        let pad = backward_pad(&sim, dir * dt, steps_per_block, &rotation, &mut scratch)?;
        steps += (PAD_BLOCKS as u64) * steps_per_block;
        // Forward.
        let mut fwd = sim;
        fwd.set_dt_yr(dir * dt)?;
        let total_blocks = ((years.abs() / w).ceil() as usize) + PAD_BLOCKS + 1;
        let mut blocks = pad;
        let mut out = Outputs::new(output_times, dir * dt, e0);
        let mut stop = None;
        out.record_at_start(&fwd, &rotation);
        'outer: for bi in 0..total_blocks {
            let mut b = Block::new(nb);
            for s in 0..steps_per_block {
                fwd.step();
                steps += 1;
                b.add(&mut fwd, &mut scratch);
                if s % 16 == 15 {
                    if let Err(e) = fwd.check() {
                        stop = Some(e);
                        break 'outer;
                    }
                }
                out.record_if_due(&fwd, &rotation);
            }
            if let Err(e) = fwd.check() {
                stop = Some(e);
                break;
            }
            blocks.push(b.mean(&rotation));
            progress((bi + 1) as f64 / total_blocks as f64);
            crate::interrupt::check(fwd.t_yr())?;
        }
        let de = ((fwd.energy() - e0) / e0).abs();
        let energy_max = out.energy_max.max(de);
        let osculating = out.osculating;
        let hist = NBodyHistory::from_blocks(&blocks, nb, dir * w);
        let t_last = hist.last_time();
        if stop.is_none() && (t_last - years) * dir < -1e-9 * years.abs() {
            return Err(Error::Integration {
                t_yr: t_last,
                message: "N-body history shorter than the run (internal)".into(),
            });
        }
        Ok((
            hist,
            NBodyRunInfo {
                energy_rel_error_max: energy_max,
                osculating,
                steps,
                rotation,
                stop,
                t_last_yr: t_last,
            },
        ))
    }

    /// The history of the block means (the first [`PAD_BLOCKS`] of them the backward pad),
    /// blocks `step` yr apart (signed) and centred on their spans.
    fn from_blocks(blocks: &[Vec<[f64; 5]>], nb: usize, step: f64) -> NBodyHistory {
        let n_nodes = blocks.len();
        let mut data: Vec<[Vec<f64>; 5]> = (0..nb)
            .map(|_| std::array::from_fn(|_| Vec::with_capacity(n_nodes)))
            .collect();
        for blk in blocks {
            for (i, el) in blk.iter().enumerate() {
                for c in 0..5 {
                    data[i][c].push(el[c]);
                }
            }
        }
        let c0 = -(PAD_BLOCKS as f64 - 0.5) * step;
        NBodyHistory {
            c0,
            step,
            n_bodies: nb,
            data,
        }
    }

    /// Number of filtered nodes.
    pub fn len(&self) -> usize {
        self.data.first().map(|d| d[0].len()).unwrap_or(0)
    }

    /// True when there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The block length (node spacing), yr.
    pub fn block_yr(&self) -> f64 {
        self.step.abs()
    }

    /// Last time (yr from the start, in the run's direction) that can be sampled.
    pub fn last_time(&self) -> f64 {
        let n = self.len();
        if n < 6 {
            return 0.0;
        }
        self.c0 + (n - 3) as f64 * self.step
    }

    /// The filtered nodes of one body: (time_yr, [a, h, k, p, q]) in time order.
    pub fn nodes(&self, body: usize) -> Vec<(f64, [f64; 5])> {
        (0..self.len())
            .map(|i| {
                (
                    self.c0 + i as f64 * self.step,
                    std::array::from_fn(|c| self.data[body][c][i]),
                )
            })
            .collect()
    }

    /// Value and d/dt (per yr) of component `c` of `body` at `t`.
    fn interp(&self, body: usize, c: usize, t: f64) -> Result<(f64, f64)> {
        let n = self.len();
        let u = (t - self.c0) / self.step;
        let i = u.floor();
        if !(i >= 2.0 && i + 3.0 <= (n - 1) as f64) {
            return Err(Error::Integration {
                t_yr: t,
                message: format!(
                    "N-body orbit history asked for t = {t} yr outside its span (up to {} yr)",
                    self.last_time()
                ),
            });
        }
        let i = i as usize;
        let y = &self.data[body][c];
        let d = |j: usize| (-y[j + 2] + 8.0 * y[j + 1] - 8.0 * y[j - 1] + y[j - 2]) / 12.0;
        let (y0, y1, d0, d1) = (y[i], y[i + 1], d(i), d(i + 1));
        let s = u - i as f64;
        let s2 = s * s;
        let s3 = s2 * s;
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        let val = h00 * y0 + h10 * d0 + h01 * y1 + h11 * d1;
        let dv = (6.0 * s2 - 6.0 * s) * y0
            + (3.0 * s2 - 4.0 * s + 1.0) * d0
            + (-6.0 * s2 + 6.0 * s) * y1
            + (3.0 * s2 - 2.0 * s) * d1;
        Ok((val, dv / self.step))
    }
}

impl OrbitHistory for NBodyHistory {
    fn n_bodies(&self) -> usize {
        self.n_bodies
    }

    fn sample(&mut self, body: usize, t_yr: f64) -> Result<OrbitSample> {
        self.sample_at(body, t_yr)
    }
}

impl NBodyHistory {
    /// The mean orbit of `body` at `t_yr` (what [`OrbitHistory::sample`] returns, without
    /// needing `&mut`).
    pub fn sample_at(&self, body: usize, t_yr: f64) -> Result<OrbitSample> {
        let (a, _) = self.interp(body, A, t_yr)?;
        let (h, _) = self.interp(body, H, t_yr)?;
        let (k, _) = self.interp(body, K, t_yr)?;
        let (p, dp) = self.interp(body, P, t_yr)?;
        let (q, dq) = self.interp(body, Q, t_yr)?;
        Ok(OrbitSample {
            a_au: a,
            h,
            k,
            p,
            q,
            dpdt_per_yr: dp,
            dqdt_per_yr: dq,
        })
    }
}

/// A filter block > 0 and a span != 0, both finite.
fn check_span(block_yr: f64, years: f64) -> Result<()> {
    if !(block_yr.is_finite() && block_yr > 0.0 && years.is_finite() && years != 0.0) {
        return Err(Error::Physics {
            context: "N-body history".into(),
            message: format!("block_yr = {block_yr} and years = {years} must be > 0 and != 0"),
        });
    }
    Ok(())
}

/// The osculating records of a run at its requested output times (at the step nearest each),
/// and the largest energy error seen there.
struct Outputs<'a> {
    times: &'a [f64],
    next: usize,
    /// The signed step, yr.
    dt_yr: f64,
    e0: f64,
    osculating: Vec<(f64, Vec<[f64; 5]>)>,
    energy_max: f64,
}

impl<'a> Outputs<'a> {
    fn new(times: &'a [f64], dt_yr: f64, e0: f64) -> Self {
        Outputs {
            times,
            next: 0,
            dt_yr,
            e0,
            osculating: Vec::new(),
            energy_max: 0.0,
        }
    }

    /// Whether the next output time is within half a step of `t` (or behind it).
    fn due(&self, t: f64) -> bool {
        let dir = self.dt_yr.signum();
        self.next < self.times.len() && (self.times[self.next] - t) * dir <= 0.5 * self.dt_yr.abs()
    }

    /// The records of the output times within half a step of the start.
    fn record_at_start(&mut self, s: &Simulation, rot: &Rotation) {
        let dir = self.dt_yr.signum();
        while self.due(s.t_yr()) && (self.times[self.next] * dir) <= 0.5 * self.dt_yr.abs() {
            self.osculating.push((s.t_yr(), osculating_record(s, rot)));
            self.next += 1;
        }
    }

    /// After a step: the record (and an energy check) if an output time is due.
    fn record_if_due(&mut self, s: &Simulation, rot: &Rotation) {
        if self.due(s.t_yr()) {
            self.osculating.push((s.t_yr(), osculating_record(s, rot)));
            let de = ((s.energy() - self.e0) / self.e0).abs();
            self.energy_max = self.energy_max.max(de);
            self.next += 1;
        }
    }
}

/// [`PAD_BLOCKS`] block means before the start: a copy of `sim` run backwards (against
/// `forward_dt_yr`), returned in time order, so that the filter has nodes on both sides of
/// t = 0.
fn backward_pad(
    sim: &Simulation,
    forward_dt_yr: f64,
    steps_per_block: u64,
    rotation: &Rotation,
    scratch: &mut StepScratch,
) -> Result<Vec<Vec<[f64; 5]>>> {
    let nb = sim.n_bodies() - 1;
    let mut back = sim.clone();
    back.set_dt_yr(-forward_dt_yr)?;
    let mut pad: Vec<Vec<[f64; 5]>> = Vec::with_capacity(PAD_BLOCKS);
    for _ in 0..PAD_BLOCKS {
        let mut b = Block::new(nb);
        for _ in 0..steps_per_block {
            back.step();
            b.add(&mut back, scratch);
        }
        back.check()?;
        pad.push(b.mean(rotation));
    }
    pad.reverse();
    Ok(pad)
}

/// Osculating heliocentric (a, h, k, p, q) of every planet of `s` (synchronised), in the
/// frame `rot` turns to.
fn osculating_record(s: &Simulation, rot: &Rotation) -> Vec<[f64; 5]> {
    let masses = s.masses_msun();
    let st = s.synchronized();
    let (hp, hv) = st.heliocentric();
    (1..masses.len())
        .map(|i| {
            let mu = crate::constants::G_AU3_MSUN_YR2 * (masses[0] + masses[i]);
            let h = cross(hp[i], hv[i]);
            let rn = norm(hp[i]);
            let e = sub(scale(cross(hv[i], h), 1.0 / mu), scale(hp[i], 1.0 / rn));
            let a = 1.0 / (2.0 / rn - dot(hv[i], hv[i]) / mu);
            mean_elements(rot.apply(h), rot.apply(e), a)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_elements_match_elements_module() {
        use crate::elements::{from_state, to_state, Elements};
        let mu = 39.4;
        for &(e, inc, longa, varpi) in &[
            (0.1, 0.2, 1.0, 2.0),
            (0.0, 0.0, 0.0, 0.0),
            (0.3, 1e-12, 0.0, 4.0),
            (0.05, 2.9, 5.0, 0.3),
        ] {
            let el = Elements {
                a_au: 1.7,
                e,
                inc,
                longa,
                varpi,
                mean_anomaly: 0.4,
            };
            let (r, v) = to_state(mu, &el);
            let h = cross(r, v);
            let ev = sub(scale(cross(v, h), 1.0 / mu), scale(r, 1.0 / norm(r)));
            let m = mean_elements(h, ev, 1.7);
            let b = from_state(mu, r, v).unwrap();
            let x = b.hkpq();
            for c in 0..4 {
                assert!((m[c + 1] - x[c]).abs() < 1e-12, "{e} {inc}: {m:?} vs {x:?}");
            }
        }
    }

    #[test]
    fn block_choice() {
        // Two planets with periods 1 and 2 yr: synodic 2 yr -> 20 yr, unless capped.
        assert!((default_block_yr(&[1.0, 2.0], 1e6) - 20.0).abs() < 1e-12);
        assert!((default_block_yr(&[1.0, 2.0], 500.0) - 10.0).abs() < 1e-12);
    }
}
