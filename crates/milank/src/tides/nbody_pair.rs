//! A star and one planet under tides, integrated as an N-body problem with the
//! constant-time-lag force (`[tides] model = "nbody"` in a tides case): the pair of a
//! [`TideSpec`] with its CTL lags, run by the Wisdom-Holman map with
//! [`crate::nbody::tides`] (REBOUNDx's `tides_constant_time_lag`) instead of the secular
//! equations of [`super::ctl`].
//!
//! Method: the planet starts at the spec's `a` and `e` (osculating, Jacobi = heliocentric
//! elements with `mu = G (M_star + M_planet)`), pericentre along x, in the x-y plane; each
//! body's spin is `Omega (sin psi, 0, cos psi)` (its rotation rate and obliquity from the
//! orbit normal, tilted towards x) and stays fixed: no spin evolution, no locking. The step
//! is `P0 / 40.3` ([`STEPS_PER_ORBIT`]; `P0` the initial period, not commensurate with it),
//! on the scalar Jacobi map with corrector 11.
//!
//! Outputs at the spec's output times (the state of the last step not after each time, at
//! most `P0 / 40.3` before it): the osculating `a` and `e` of the relative orbit, each
//! body's obliquity (the angle of its fixed spin from the current orbit normal), its
//! rotation period (fixed) and the instantaneous power dissipated in it
//! ([`crate::nbody::CtlTide::dissipated_power`]), not locked.
//!
//! Validity: that of [`crate::nbody::tides`] (weak friction, spins fixed: the spins' angular
//! momentum must dwarf what the orbit exchanges with them); the osculating values carry the
//! tide's short-period terms (relative size ~`3 k2 (M_s/M_t) (R/a)^5`), which the secular
//! models average away. A run of more than [`MAX_STEPS`] steps is refused before it starts.

use super::evolve::{LockRule, TideHistory, TideModel};
use super::spec::TideSpec;
use super::{PerBody, TidalBody};
use crate::constants::{DAYS_PER_YEAR, G_AU3_MSUN_YR2};
use crate::elements::{cross, dot, from_state, norm, Elements, Vec3};
use crate::error::{Error, Result};
use crate::nbody::{Corrector, CtlTide, ElementFrame, NbodyMap, Simulation, WhOptions};

/// Steps per initial orbital period.
pub const STEPS_PER_ORBIT: f64 = 40.3;

/// The most steps a run may take (about an hour of one core at ~300 ns per step).
pub const MAX_STEPS: f64 = 1e10;

/// The spin vector of `b`, rad/yr: its rate, tilted by its obliquity from +z towards +x.
fn spin_vector(b: &TidalBody) -> Vec3 {
    let (s, c) = b.obliquity_rad.sin_cos();
    [b.rot_rate_rad_yr * s, 0.0, b.rot_rate_rad_yr * c]
}

/// The tide of `b` with lag `tau_yr`.
fn tide(b: &TidalBody, tau_yr: f64) -> CtlTide {
    CtlTide::new(b.radius_au, b.k2, tau_yr, spin_vector(b))
}

/// Checks that `spec` can run in the N-body map (CTL lags, no locking, at most
/// [`MAX_STEPS`] steps; the rest is [`TideSpec::validate`]'s): the step, yr, and the lags.
pub fn check(spec: &TideSpec) -> Result<(f64, PerBody<f64>)> {
    let TideModel::Ctl { tau_yr } = spec.model else {
        return Err(Error::Invalid {
            key: "tides.model".into(),
            message: "the N-body pair takes the constant-time-lag tide (time lags, not Q)".into(),
        });
    };
    if spec.lock != LockRule::default() {
        let l = &spec.lock;
        let which = if l.force_eq_spin.star || l.force_eq_spin.planet {
            "force_eq_spin"
        } else {
            "max_lock_diff"
        };
        return Err(Error::Invalid {
            key: format!("tides.{which}"),
            message: "the N-body pair holds the spins fixed: no locking (remove max_lock_diff \
                      and force_eq_spin)"
                .into(),
        });
    }
    let dt = std::f64::consts::TAU / spec.state.mean_motion_rad_yr() / STEPS_PER_ORBIT;
    let steps = spec.years / dt;
    if steps > MAX_STEPS {
        return Err(Error::Invalid {
            key: "tides.years".into(),
            message: format!(
                "{} yr is {} steps of the N-body map (P / {STEPS_PER_ORBIT}), more than the {} \
                 it may take: shorten the run or use model = \"ctl\"",
                crate::error::fmt_number(spec.years),
                crate::error::fmt_number(steps.round()),
                crate::error::fmt_number(MAX_STEPS)
            ),
        });
    }
    Ok((dt, tau_yr))
}

/// The pair of `spec` in the N-body map with both tides ([`check`]ed).
fn build(spec: &TideSpec) -> Result<(Simulation, PerBody<CtlTide>)> {
    let (dt, tau_yr) = check(spec)?;
    let s = &spec.state;
    let tides = PerBody {
        star: tide(&s.star, tau_yr.star),
        planet: tide(&s.planet, tau_yr.planet),
    };
    let el = Elements {
        a_au: s.a_au,
        e: s.e,
        inc: 0.0,
        longa: 0.0,
        varpi: 0.0,
        mean_anomaly: 0.0,
    };
    let opts = WhOptions::new(dt)
        .with_map(NbodyMap::Jacobi {
            corrector: Corrector::Order11,
        })
        .with_tide(0, tides.star)
        .with_tide(1, tides.planet);
    let sim = Simulation::from_elements(
        s.star.mass_msun,
        &[(s.planet.mass_msun, el)],
        ElementFrame::Jacobi,
        opts,
    )?;
    Ok((sim, tides))
}

/// Angle between `a` and `b`, rad.
fn angle(a: Vec3, b: Vec3) -> f64 {
    norm(cross(a, b)).atan2(dot(a, b))
}

/// Runs the pair of `spec` (model CTL, no locking) in the N-body map to the spec's output
/// times (module docs). Errors for another model, locking, too many steps, or a run that
/// stops (the planet reaching the star, an unbound orbit).
pub fn evolve_nbody(spec: &TideSpec) -> Result<TideHistory> {
    spec.validate()?;
    let times = spec.output_times()?;
    let (mut sim, tides) = build(spec)?;
    let s = &spec.state;
    let (m0, m1) = (s.star.mass_msun, s.planet.mass_msun);
    let mu = G_AU3_MSUN_YR2 * (m0 + m1);
    let period_days = |b: &TidalBody| std::f64::consts::TAU / b.rot_rate_rad_yr * DAYS_PER_YEAR;
    let n = times.len();
    let mut h = TideHistory {
        t_yr: times.clone(),
        a_au: Vec::with_capacity(n),
        e: Vec::with_capacity(n),
        rot_period_days: PerBody {
            star: vec![period_days(&s.star); n],
            planet: vec![period_days(&s.planet); n],
        },
        obliquity_rad: PerBody {
            star: Vec::with_capacity(n),
            planet: Vec::with_capacity(n),
        },
        heating_msun_au2_yr3: PerBody {
            star: Vec::with_capacity(n),
            planet: Vec::with_capacity(n),
        },
        locked: PerBody {
            star: vec![false; n],
            planet: vec![false; n],
        },
        lock_time_yr: PerBody::default(),
        steps: 0,
    };
    for &t in &times {
        sim.integrate_to(t)?;
        let st = sim.synchronized();
        let d = crate::elements::sub(st.pos_au[1], st.pos_au[0]);
        let v = crate::elements::sub(st.vel_au_yr[1], st.vel_au_yr[0]);
        let el = from_state(mu, d, v).ok_or_else(|| Error::Integration {
            t_yr: sim.t_yr(),
            message: "the planet's orbit is unbound or degenerate".into(),
        })?;
        h.a_au.push(el.a_au);
        h.e.push(el.e);
        let normal = cross(d, v);
        h.obliquity_rad
            .star
            .push(angle(tides.star.spin_rad_yr, normal));
        h.obliquity_rad
            .planet
            .push(angle(tides.planet.spin_rad_yr, normal));
        let neg = |x: Vec3| [-x[0], -x[1], -x[2]];
        h.heating_msun_au2_yr3
            .star
            .push(tides.star.dissipated_power(m1, neg(d), neg(v)));
        h.heating_msun_au2_yr3
            .planet
            .push(tides.planet.dissipated_power(m0, d, v));
    }
    h.steps = (sim.t_yr() / sim.dt_yr()).round() as u64;
    Ok(h)
}
