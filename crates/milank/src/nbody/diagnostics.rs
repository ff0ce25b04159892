//! Diagnostics of an N-body run: total energy (with the GR potential), angular momentum,
//! mutual Hill radii for close-encounter detection, and a least-squares trend for checking
//! that an energy error has no secular growth.
//!
//! # When to use it
//! Energy and angular momentum from a *synchronised* barycentric state
//! ([`super::whfast::Simulation::synchronized`]) measure the accuracy of a run: for the WH
//! map the relative energy error is bounded and oscillates (a symplectic map conserves a
//! nearby "shadow" Hamiltonian exactly, Wisdom & Holman 1991; Rein & Tamayo 2015, Sect. 3),
//! so a trend in it signals a bug, round-off random walk (grows like sqrt(steps)) or chaos.
//!
//! # Close encounters
//! The mutual Hill radius (Chambers, Wetherill & Boss 1996, Icarus 119, 261) is
//! `R_H,ij = ((m_i + m_j) / (3 m_0))^(1/3) (a_i + a_j) / 2`. The WH splitting assumes the
//! planet-planet interaction is small compared with the Kepler part; inside about one mutual
//! Hill radius it is not, the map loses accuracy and the secular picture is meaningless, so
//! the integrator stops the run there ([`super::whfast::WhOptions::encounter_hill_factor`],
//! default 1). Orbits closer than `2 sqrt(3) R_H` are Hill-unstable (Gladman 1993, Icarus
//! 106, 247), which is the physical reason such encounters happen at all.

use crate::constants::G_AU3_MSUN_YR2;
use crate::elements::{cross, dot, norm, sub, Vec3};

use super::gr::gr_potential_energy;

/// Total energy (Msun au^2/yr^2) of barycentric positions and velocities: kinetic, pairwise
/// Newtonian potential and, for planets with `gr[i-1]`, the GR potential of
/// [`super::gr`]. `gr` may be empty (no GR) or have one entry per planet.
pub fn total_energy(masses_msun: &[f64], pos_au: &[Vec3], vel_au_yr: &[Vec3], gr: &[bool]) -> f64 {
    let n = masses_msun.len();
    let mut kin = 0.0;
    let mut pot = 0.0;
    for i in 0..n {
        kin += 0.5 * masses_msun[i] * dot(vel_au_yr[i], vel_au_yr[i]);
        for j in (i + 1)..n {
            let d = norm(sub(pos_au[j], pos_au[i]));
            pot -= G_AU3_MSUN_YR2 * masses_msun[i] * masses_msun[j] / d;
        }
    }
    let mu0 = G_AU3_MSUN_YR2 * masses_msun[0];
    for (i, &flag) in gr.iter().enumerate() {
        if flag {
            let d = norm(sub(pos_au[i + 1], pos_au[0]));
            pot += gr_potential_energy(mu0, masses_msun[i + 1], d);
        }
    }
    kin + pot
}

/// Total angular momentum `sum m r x v` (Msun au^2/yr) about the origin.
pub fn angular_momentum(masses_msun: &[f64], pos_au: &[Vec3], vel_au_yr: &[Vec3]) -> Vec3 {
    let mut l = [0.0; 3];
    for i in 0..masses_msun.len() {
        let c = cross(pos_au[i], vel_au_yr[i]);
        for k in 0..3 {
            l[k] += masses_msun[i] * c[k];
        }
    }
    l
}

/// Mutual Hill radius (au) of planets of masses `m_i`, `m_j` with semi-major axes `a_i`, `a_j`
/// around a star of mass `m0`.
pub fn mutual_hill_radius(
    m0_msun: f64,
    m_i_msun: f64,
    m_j_msun: f64,
    a_i_au: f64,
    a_j_au: f64,
) -> f64 {
    ((m_i_msun + m_j_msun) / (3.0 * m0_msun)).cbrt() * 0.5 * (a_i_au + a_j_au)
}

/// Least-squares line `y = c + slope x`: returns `(slope, standard error of the slope)`,
/// the latter from the residual scatter assuming independent residuals (it underestimates
/// the uncertainty of a correlated, oscillating signal). `None` for fewer than 3 points or
/// constant x.
pub fn linear_trend(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len().min(y.len());
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let mx = x[..n].iter().sum::<f64>() / nf;
    let my = y[..n].iter().sum::<f64>() / nf;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for k in 0..n {
        sxx += (x[k] - mx) * (x[k] - mx);
        sxy += (x[k] - mx) * (y[k] - my);
    }
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let c = my - slope * mx;
    let ssr: f64 = (0..n).map(|k| (y[k] - c - slope * x[k]).powi(2)).sum();
    let se = (ssr / (nf - 2.0) / sxx).sqrt();
    Some((slope, se))
}
