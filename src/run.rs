//! Running a case: the orbit model chosen in `[run]`, the spin of every body that has one,
//! and the outputs of the `run` command (per-body CSV tables and `summary.json`).

use std::path::Path;
use std::time::Instant;

use serde_json::{json, Map, Value};

use crate::config::{Case, Model, System};
use crate::constants::{ARCSEC_PER_RAD, DEG_PER_RAD};
use crate::elements::{from_hkpq, wrap_pi};
use crate::error::{Error, Result};
use crate::io::{fmt_f64, OutputDir};
use crate::orbit::ll2::LaplaceLagrange;
use crate::orbit::rd4::{validity_warnings, Rd4History};
use crate::orbit::OrbitHistory;
use crate::spin::{integrate_spin, SpinParams, SpinSample, SpinState};

/// One output row of a body's orbit (frame of the run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitRow {
    pub t_yr: f64,
    pub a_au: f64,
    pub hkpq: [f64; 4],
}

impl OrbitRow {
    /// (e, inc, longa, varpi), radians.
    pub fn elements(&self) -> (f64, f64, f64, f64) {
        from_hkpq(self.hkpq)
    }
}

/// The time series of one body; `spin` is present for a body with a `[body.spin]`, one
/// sample per orbit row.
#[derive(Debug, Clone)]
pub struct BodySeries {
    pub name: String,
    pub orbit: Vec<OrbitRow>,
    pub spin: Option<Vec<SpinSample>>,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub model: Model,
    pub years: f64,
    pub bodies: Vec<BodySeries>,
    pub warnings: Vec<String>,
    /// Wall-clock seconds.
    pub run_time_s: f64,
    /// False when the run stopped early (its error is in `stop_reason`).
    pub complete: bool,
    pub stop_reason: Option<String>,
    /// When it stopped early: the time, yr.
    pub stopped_at_yr: Option<f64>,
    /// N-body: largest relative energy error over the run.
    pub energy_rel_error_max: Option<f64>,
    /// N-body: the averaging block, yr, and the steps taken.
    pub nbody_block_yr: Option<f64>,
    pub nbody_steps: Option<u64>,
}

impl RunResult {
    /// For a run that stopped early: the [`Error::Stopped`] to report after its partial
    /// output was written, with `where_` (e.g. "the output up to then is in DIR") appended.
    pub fn stop_error(&self, where_: &str) -> Option<Error> {
        if self.complete {
            return None;
        }
        Some(Error::Stopped {
            t_yr: self.stopped_at_yr.unwrap_or(f64::NAN),
            message: format!("{}; {where_}", self.stop_reason.clone().unwrap_or_default()),
        })
    }
}

/// Output times 0, T, 2T, ... up to and including `years` (sign of `years`).
pub fn output_times(years: f64, output_years: f64) -> Vec<f64> {
    let n = (years.abs() / output_years + 1e-9).floor() as usize;
    let dir = years.signum();
    let mut t: Vec<f64> = (0..=n).map(|i| dir * i as f64 * output_years).collect();
    if (t[n] - years).abs() > 1e-9 * years.abs() {
        t.push(years);
    }
    t
}

/// Runs the orbit model of `case` on the prepared `sys`.
pub fn run_orbits(case: &Case, sys: &System, progress: bool) -> Result<RunResult> {
    let start = Instant::now();
    let times = output_times(case.run.years, case.run.output_years);
    let mut warnings = case.warnings.clone();
    let nb = sys.bodies.len();
    let mut series: Vec<BodySeries> = sys
        .bodies
        .iter()
        .map(|b| BodySeries {
            name: b.name.clone(),
            orbit: Vec::with_capacity(times.len()),
            spin: None,
        })
        .collect();
    let spin_bodies: Vec<usize> = (0..nb).filter(|&j| sys.bodies[j].spin.is_some()).collect();
    let spin_opts = spin_options(case.run.tolerance);
    // N-body extras: energy error, averaging block, steps, early stop.
    let mut nbody = None;
    match case.run.model {
        Model::Ll2 => {
            warnings.extend(
                validity_warnings(sys)
                    .into_iter()
                    .filter(|w| w.contains("mean-motion resonance")),
            );
            let ll = LaplaceLagrange::from_system(sys)?;
            for &j in &spin_bodies {
                let mut hist = ll.clone();
                let (p, init) = spin_setup(sys, j)?;
                series[j].spin = Some(integrate_spin(
                    &mut hist, j, &p, init, 0.0, &times, spin_opts,
                )?);
            }
            for &t in &times {
                for (j, s) in series.iter_mut().enumerate() {
                    s.orbit.push(OrbitRow {
                        t_yr: t,
                        a_au: ll.input.a_au[j],
                        hkpq: ll.hkpq(j, t),
                    });
                }
            }
        }
        Model::Rd4 => {
            warnings.extend(validity_warnings(sys));
            let mut hist = Rd4History::from_system(sys, case.run.years, case.run.tolerance)?;
            hist.record_at(times.clone());
            let bar = progress_bar(progress, case.run.years);
            // The first spin body drives the orbit integrator (recording the orbit outputs
            // on the way); further spin bodies re-run the (deterministic) orbit.
            for (k, &j) in spin_bodies.iter().enumerate() {
                let (p, init) = spin_setup(sys, j)?;
                let samples = if k == 0 {
                    let mut tracked = Tracked {
                        inner: &mut hist,
                        bar: &bar,
                        years: case.run.years,
                    };
                    integrate_spin(&mut tracked, j, &p, init, 0.0, &times, spin_opts)?
                } else {
                    let mut h2 = Rd4History::from_system(sys, case.run.years, case.run.tolerance)?;
                    integrate_spin(&mut h2, j, &p, init, 0.0, &times, spin_opts)?
                };
                series[j].spin = Some(samples);
            }
            if spin_bodies.is_empty() {
                let chunk = case.run.years / 200.0;
                for c in 1..=200 {
                    let t = if c == 200 {
                        case.run.years
                    } else {
                        chunk * c as f64
                    };
                    hist.state_at(t)?;
                    hist.release_before(t);
                    bar.set_position(c);
                }
            } else {
                hist.run_to_end()?;
            }
            bar.finish_and_clear();
            let a = hist.model().a_au().to_vec();
            for (t, y) in hist.take_recorded() {
                for (j, s) in series.iter_mut().enumerate() {
                    s.orbit.push(OrbitRow {
                        t_yr: t,
                        a_au: a[j],
                        hkpq: [y[4 * j], y[4 * j + 1], y[4 * j + 2], y[4 * j + 3]],
                    });
                }
            }
        }
        Model::Nbody => {
            let out = run_nbody(case, sys, &times, progress, &mut warnings)?;
            for (j, s) in series.iter_mut().enumerate() {
                s.orbit = out.orbit[j].clone();
                s.spin = out.spin[j].clone();
            }
            nbody = Some((out.energy_rel_error_max, out.block_yr, out.steps, out.stop));
        }
    }
    let (energy, block, steps, stop) = match nbody {
        Some((e, b, n, stop)) => (Some(e), Some(b), Some(n), stop),
        None => (None, None, None, None),
    };
    Ok(RunResult {
        model: case.run.model,
        years: case.run.years,
        bodies: series,
        warnings,
        run_time_s: start.elapsed().as_secs_f64(),
        complete: stop.is_none(),
        stopped_at_yr: stop.as_ref().map(|e| match e {
            Error::Stopped { t_yr, .. } | Error::Integration { t_yr, .. } => *t_yr,
            _ => f64::NAN,
        }),
        stop_reason: stop.map(|e| match e {
            Error::Stopped { message, .. } | Error::Integration { message, .. } => message,
            other => other.to_string(),
        }),
        energy_rel_error_max: energy,
        nbody_block_yr: block,
        nbody_steps: steps,
    })
}

/// An N-body run's outputs, per body.
pub struct NbodyOutcome {
    pub orbit: Vec<Vec<OrbitRow>>,
    pub spin: Vec<Option<Vec<SpinSample>>>,
    pub energy_rel_error_max: f64,
    pub block_yr: f64,
    pub steps: u64,
    pub stop: Option<Error>,
    /// The filtered history (mean orbits), for spectra and comparisons.
    pub history: crate::nbody::NBodyHistory,
}

/// Builds the N-body simulation of a prepared system: from its barycentric states when it
/// has them, else from its elements read as `[run] elements` says.
pub fn build_simulation(case: &Case, sys: &System) -> Result<crate::nbody::Simulation> {
    use crate::config::ElementFrame as CfgFrame;
    use crate::nbody::{ElementFrame, Simulation, WhOptions};
    let inner = &sys.bodies[0];
    let p_inner_yr = std::f64::consts::TAU
        / crate::orbit::ll2::mean_motion_rad_yr(
            sys.star_mass_msun,
            inner.mass_msun,
            inner.elements.a_au,
        );
    let dt_yr = match case.run.dt_days {
        Some(d) => d / crate::constants::DAYS_PER_YEAR,
        None => p_inner_yr / 20.0,
    };
    let mut opts = WhOptions::new(dt_yr);
    opts.gr = sys.bodies.iter().map(|b| b.gr).collect();
    match case.run.nbody_map {
        crate::config::NbodyMap::Jacobi => {}
        map => {
            opts.corrector_order = 0;
            opts.coordinates = crate::nbody::Coordinates::DemocraticHeliocentric;
            if map == crate::config::NbodyMap::DemocraticLanes {
                if sys.bodies.len() > crate::nbody::lanes::LANES {
                    return Err(Error::Config {
                        file: case.path.clone(),
                        key: "run.nbody_map".into(),
                        message: format!(
                            "\"democratic_lanes\" holds at most {} planets; this case has {} (use \"democratic\" or \"jacobi\")",
                            crate::nbody::lanes::LANES,
                            sys.bodies.len()
                        ),
                    });
                }
                opts.vectorized = true;
            }
        }
    }
    let names: Vec<&str> = std::iter::once("star")
        .chain(sys.bodies.iter().map(|b| b.name.as_str()))
        .collect();
    let mut sim = match (sys.star_state, sys.bodies.iter().all(|b| b.state.is_some())) {
        (Some((rs, vs)), true) => {
            let mut m = vec![sys.star_mass_msun];
            let mut pos = vec![rs];
            let mut vel = vec![vs];
            for b in &sys.bodies {
                let (r, v) = b.state.expect("checked");
                m.push(b.mass_msun);
                pos.push(r);
                vel.push(v);
            }
            Simulation::from_barycentric(&m, &pos, &vel, opts)?
        }
        _ => {
            let planets: Vec<(f64, crate::elements::Elements)> = sys
                .bodies
                .iter()
                .map(|b| (b.mass_msun, b.elements))
                .collect();
            let frame = match case.run.elements {
                CfgFrame::Jacobi => ElementFrame::Jacobi,
                CfgFrame::Heliocentric => ElementFrame::Heliocentric,
            };
            Simulation::from_elements(sys.star_mass_msun, &planets, frame, opts)?
        }
    };
    sim.set_names(&names)?;
    Ok(sim)
}

/// Runs the N-body model and the spins it drives.
pub fn run_nbody(
    case: &Case,
    sys: &System,
    times: &[f64],
    progress: bool,
    warnings: &mut Vec<String>,
) -> Result<NbodyOutcome> {
    use crate::config::NbodyOutput;
    use crate::nbody::{default_block_yr, NBodyHistory};
    let sim = build_simulation(case, sys)?;
    let dt = sim.dt_yr();
    let inner = &sys.bodies[0];
    let periods: Vec<f64> = sys
        .bodies
        .iter()
        .map(|b| {
            std::f64::consts::TAU
                / crate::orbit::ll2::mean_motion_rad_yr(
                    sys.star_mass_msun,
                    b.mass_msun,
                    b.elements.a_au,
                )
        })
        .collect();
    if dt.abs() > periods[0] / 10.0 {
        warnings.push(format!(
            "dt = {:.4} d is more than a tenth of the innermost orbital period ({:.4} d, body \"{}\"): \
             the Wisdom-Holman map loses accuracy (use <= 1/20)",
            dt * crate::constants::DAYS_PER_YEAR,
            periods[0] * crate::constants::DAYS_PER_YEAR,
            inner.name
        ));
    }
    let block = match case.run.filter_years {
        Some(b) => b,
        None => {
            let ll = LaplaceLagrange::from_system(sys)?;
            let fastest = ll
                .ecc
                .freq_rad_yr
                .iter()
                .chain(&ll.inc.freq_rad_yr)
                .map(|f| f.abs())
                .fold(0.0, f64::max);
            default_block_yr(&periods, std::f64::consts::TAU / fastest)
        }
    };
    let bar = progress_bar(progress, case.run.years);
    let mut prog = |f: f64| bar.set_position((200.0 * f) as u64);
    let (mut hist, info) = NBodyHistory::run(sim, case.run.years, block, times, true, &mut prog)?;
    bar.finish_and_clear();
    let dir = case.run.years.signum();
    let t_last = info.t_last_yr;
    let usable: Vec<f64> = times
        .iter()
        .copied()
        .filter(|t| (t - t_last) * dir <= 1e-9 * t_last.abs().max(1.0))
        .collect();
    let nb = sys.bodies.len();
    let mut orbit: Vec<Vec<OrbitRow>> = vec![Vec::with_capacity(usable.len()); nb];
    match case.run.nbody_output {
        NbodyOutput::Filtered => {
            for &t in &usable {
                for (j, o) in orbit.iter_mut().enumerate() {
                    let smp = hist.sample(j, t)?;
                    o.push(OrbitRow {
                        t_yr: t,
                        a_au: smp.a_au,
                        hkpq: [smp.h, smp.k, smp.p, smp.q],
                    });
                }
            }
        }
        NbodyOutput::Osculating => {
            for (t, els) in info.osculating.iter().take(usable.len()) {
                for (j, o) in orbit.iter_mut().enumerate() {
                    let el = els[j];
                    o.push(OrbitRow {
                        t_yr: *t,
                        a_au: el[0],
                        hkpq: [el[1], el[2], el[3], el[4]],
                    });
                }
            }
        }
    }
    let mut spin = vec![None; nb];
    for j in 0..nb {
        let Some(sp) = sys.bodies[j].spin.as_ref() else {
            continue;
        };
        let (p, _) = spin_setup(sys, j)?;
        // The spin axis is fixed in space: take it from the run's frame into the N-body
        // run's invariable plane and measure it against the mean orbit at t = 0.
        let el = &sys.bodies[j].elements;
        let s_vec = crate::elements::spin_vector(sp.obliquity, sp.psi, el.inc, el.longa);
        let s_new = info.rotation.apply(s_vec);
        let o0 = hist.sample(j, 0.0)?;
        let (obl, psi) = crate::elements::spin_angles(s_new, o0.inc(), o0.longa());
        let mut p = p;
        if p.forced_precession_ref_obliquity_rad.is_some() {
            p.forced_precession_ref_obliquity_rad = Some(obl);
        }
        let init = SpinState::from_angles(obl, psi);
        let mut h = hist.clone();
        let samples = integrate_spin(
            &mut h,
            j,
            &p,
            init,
            0.0,
            &usable,
            spin_options(case.run.tolerance),
        )?;
        // (With osculating output the orbit rows sit at step times, within half a step of
        // the output times at which the spin is reported.)
        spin[j] = Some(samples);
    }
    Ok(NbodyOutcome {
        orbit,
        spin,
        energy_rel_error_max: info.energy_rel_error_max,
        block_yr: hist.block_yr(),
        steps: info.steps,
        stop: info.stop,
        history: hist,
    })
}

/// An orbit history that moves a progress bar as the spin solver asks for later times.
struct Tracked<'a> {
    inner: &'a mut dyn OrbitHistory,
    bar: &'a indicatif::ProgressBar,
    years: f64,
}

impl OrbitHistory for Tracked<'_> {
    fn n_bodies(&self) -> usize {
        self.inner.n_bodies()
    }
    fn sample(&mut self, body: usize, t_yr: f64) -> Result<crate::orbit::OrbitSample> {
        let pos = (200.0 * t_yr / self.years).clamp(0.0, 200.0) as u64;
        if pos > self.bar.position() {
            self.bar.set_position(pos);
        }
        self.inner.sample(body, t_yr)
    }
    fn release_before(&mut self, t_yr: f64) {
        self.inner.release_before(t_yr)
    }
}

/// Spin integrator options for a case tolerance (relative; the spin vector is a unit vector,
/// so the absolute floor is a small multiple of it).
pub fn spin_options(tolerance: f64) -> crate::integrate::Options {
    crate::integrate::Options {
        rtol: tolerance,
        atol: tolerance * 1e-2,
        ..Default::default()
    }
}

/// Spin parameters and initial state of body `j` of a prepared system.
pub fn spin_setup(sys: &System, j: usize) -> Result<(SpinParams, SpinState)> {
    let b = &sys.bodies[j];
    let ctx = || format!("body \"{}\"", b.name);
    let s = b.spin.as_ref().ok_or_else(|| Error::Physics {
        context: ctx(),
        message: "has no spin".into(),
    })?;
    let p = SpinParams {
        star_mass_msun: sys.star_mass_msun,
        body_mass_msun: b.mass_msun,
        radius_au: b.radius_au.ok_or_else(|| Error::Physics {
            context: ctx(),
            message: "a spin needs radius_rearth".into(),
        })?,
        rot_period_days: s.physics.rot_period_days,
        moi: s.physics.moi,
        j2: s.physics.j2,
        forced_precession_arcsec_yr: s.physics.forced_precession_arcsec_yr,
        forced_precession_ref_obliquity_rad: if s.physics.forced_precession_cos_scaling {
            Some(s.obliquity)
        } else {
            None
        },
        gr: b.gr,
    };
    Ok((p, SpinState::from_angles(s.obliquity, s.psi)))
}

/// A progress bar on a terminal (hidden when stderr is not a terminal or `show` is false).
pub fn progress_bar(show: bool, years: f64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !show || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(200);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{spinner}} {{bar:40}} {{percent:>3}}% of {years:.3e} yr, ETA {{eta}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

fn minmax(it: impl Iterator<Item = f64>) -> (f64, f64) {
    it.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

/// Builds `summary.json`.
pub fn summary_json(case: &Case, res: &RunResult) -> Value {
    let mut bodies = Map::new();
    for b in &res.bodies {
        let (e_min, e_max) = minmax(b.orbit.iter().map(|r| r.elements().0));
        let (i_min, i_max) = minmax(b.orbit.iter().map(|r| r.elements().1 * DEG_PER_RAD));
        let mut v = json!({
            "e_min": e_min, "e_max": e_max,
            "inc_min_deg": i_min, "inc_max_deg": i_max,
        });
        if let Some(sp) = &b.spin {
            let (o_min, o_max) = minmax(sp.iter().map(|s| s.obliquity_rad * DEG_PER_RAD));
            v["obliquity_min_deg"] = json!(o_min);
            v["obliquity_max_deg"] = json!(o_max);
            v["obliquity_amplitude_deg"] = json!(o_max - o_min);
            let (r_min, r_max) =
                minmax(sp.iter().map(|s| s.precession_rate_rad_yr * ARCSEC_PER_RAD));
            v["precession_rate_min_arcsec_yr"] = json!(r_min);
            v["precession_rate_max_arcsec_yr"] = json!(r_max);
            let angle: Vec<f64> = b
                .orbit
                .iter()
                .zip(sp)
                .map(|(o, s)| s.psi_rad + o.elements().2)
                .collect();
            v["psi_plus_longa"] = libration_json(&angle);
        }
        bodies.insert(b.name.clone(), v);
    }
    json!({
        "case": case.name,
        "case_file": case.path.display().to_string(),
        "model": res.model.as_str(),
        "years": res.years,
        "output_years": case.run.output_years,
        "complete": res.complete,
        "stop_reason": res.stop_reason,
        "run_time_s": res.run_time_s,
        "milank_version": env!("CARGO_PKG_VERSION"),
        "warnings": res.warnings,
        "bodies": bodies,
        "energy_rel_error_max": res.energy_rel_error_max,
        "nbody_filter_years": res.nbody_block_yr,
        "nbody_steps": res.nbody_steps,
        "nbody_map": (res.model == Model::Nbody).then(|| case.run.nbody_map.as_str()),
        // Which compiled kernels ran the lanes: runs on different instruction sets agree to
        // rounding, which chaos amplifies over Myr.
        "nbody_lane_kernels": (res.model == Model::Nbody
            && case.run.nbody_map == crate::config::NbodyMap::DemocraticLanes)
            .then(|| format!("{:?}", crate::nbody::lanes::kernels_for_cpu())),
        "stopped_at_yr": res.stopped_at_yr,
    })
}

/// CSV text of one body's table.
pub fn body_csv(b: &BodySeries) -> String {
    let mut s = String::with_capacity(b.orbit.len() * 240);
    s.push_str("time_yr,a_au,e,inc_deg,longa_deg,varpi_deg,h,k,p,q");
    if b.spin.is_some() {
        s.push_str(
            ",obliquity_deg,precession_angle_deg,psi_plus_longa_deg,precession_rate_arcsec_yr",
        );
    }
    s.push('\n');
    for (i, r) in b.orbit.iter().enumerate() {
        let (e, inc, longa, varpi) = r.elements();
        let cols = [
            r.t_yr,
            r.a_au,
            e,
            inc * DEG_PER_RAD,
            longa * DEG_PER_RAD,
            varpi * DEG_PER_RAD,
            r.hkpq[0],
            r.hkpq[1],
            r.hkpq[2],
            r.hkpq[3],
        ];
        let mut line: Vec<String> = cols.iter().map(|x| fmt_f64(*x)).collect();
        if let Some(sp) = &b.spin {
            let x = &sp[i];
            line.push(fmt_f64(x.obliquity_rad * DEG_PER_RAD));
            line.push(fmt_f64(x.psi_rad * DEG_PER_RAD));
            line.push(fmt_f64(wrap_pi(x.psi_rad + longa) * DEG_PER_RAD));
            line.push(fmt_f64(x.precession_rate_rad_yr * ARCSEC_PER_RAD));
        }
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// Writes a run's outputs into `dir` atomically.
pub fn write_run(dir: &Path, case: &Case, res: &RunResult) -> Result<std::path::PathBuf> {
    let out = OutputDir::create(dir)?;
    for b in &res.bodies {
        out.write(&format!("{}.csv", b.name), body_csv(b).as_bytes())?;
    }
    let summary = serde_json::to_string_pretty(&summary_json(case, res)).expect("json");
    out.write("summary.json", summary.as_bytes())?;
    out.commit()
}

/// Libration of an angle series (rad) as JSON: librates about a centre with a half-width, or
/// circulates.
fn libration_json(angle: &[f64]) -> Value {
    use crate::analysis::libration::{classify_libration, Libration};
    match classify_libration(angle) {
        Ok(Libration::Librates {
            center_rad,
            half_width_rad,
        }) => json!({
            "librates": true,
            "center_deg": wrap_pi(center_rad) * DEG_PER_RAD,
            "half_width_deg": half_width_rad * DEG_PER_RAD,
        }),
        Ok(Libration::Circulates) => json!({ "librates": false }),
        Err(_) => Value::Null,
    }
}
