//! Typed warnings: what a run, a map or a comparison found questionable before or while it
//! ran, never an error. Each variant carries the numbers behind it; its `Display` is the
//! sentence printed on standard error and stored in `summary.json` (`"warnings"`).
//!
//! Code that reacts to a warning matches its variant (for example [`Warning::affects`]
//! decides which orbit models a validity warning concerns); nothing matches the text.

use std::fmt;

/// A warning about a case, a model's validity, or a comparison's inputs.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// The apocentre of a body lies beyond the pericentre of the next one out: the secular
    /// expansion in e converges slowly (both secular models), and the orbits can meet (an
    /// N-body run's close-encounter check may stop it). Printed for every model.
    SlowSecularConvergence {
        /// The inner body.
        inner: String,
        /// The outer body.
        outer: String,
        /// Apocentre of the inner body, au.
        apocentre_au: f64,
        /// Pericentre of the outer body, au.
        pericentre_au: f64,
    },
    /// Neighbours within [`crate::system::MMR_CLOSENESS`] of a first-order mean-motion
    /// resonance (j+1):j, whose terms no secular model has (both secular models).
    NearMeanMotionResonance {
        /// The inner body.
        inner: String,
        /// The outer body.
        outer: String,
        /// Orbital period ratio outer/inner.
        period_ratio: f64,
        /// The resonance is (j+1):j.
        j: u32,
        /// |ratio / ((j+1)/j) - 1|.
        offset: f64,
    },
    /// e above the 4th-order model's range (RD4).
    HighEccentricity {
        /// The body.
        body: String,
        /// Its eccentricity.
        e: f64,
        /// The limit, [`crate::system::RD4_E_MAX`].
        limit: f64,
    },
    /// Mutual inclination above the 4th-order model's range (RD4).
    HighMutualInclination {
        /// First body.
        a: String,
        /// Second body.
        b: String,
        /// Mutual inclination, deg.
        mutual_deg: f64,
        /// The limit, deg ([`crate::system::RD4_MUTUAL_INC_MAX_DEG`]).
        limit_deg: f64,
    },
    /// The N-body step is more than a tenth of the innermost orbital period.
    LargeTimeStep {
        /// The step, days.
        dt_days: f64,
        /// The innermost orbital period, days.
        period_days: f64,
        /// The innermost body.
        body: String,
    },
    /// A body of more than [`crate::system::MASSIVE_COMPANION_RATIO`] of the star's mass.
    MassiveCompanion {
        /// The body.
        body: String,
        /// Its mass over the star's.
        mass_ratio: f64,
        /// The limit.
        limit: f64,
    },
    /// Neighbours closer than 2 sqrt(3) mutual Hill radii (Gladman 1993).
    HillUnstable {
        /// The inner body.
        inner: String,
        /// The outer body.
        outer: String,
        /// Their separation a2 - a1 in mutual Hill radii.
        separation_hill: f64,
    },
    /// A spin the tide slowed out of the gyroscopic regime DISTROT assumes during the run
    /// (`alpha / Omega` above the limit a case is refused at before it starts, `limit`).
    SpinLeftGyroscopicRegime {
        /// The body.
        body: String,
        /// The first output time at which it was outside, yr.
        t_yr: f64,
        /// Its rotation period then, days.
        rot_period_days: f64,
        /// `alpha / Omega` then.
        ratio: f64,
        /// The limit (the spin model's `MAX_ALPHA_OVER_SPIN`).
        limit: f64,
    },
    /// A peers file (reference values of another code) could not be used, or one of its
    /// values looks like another mode numbering.
    Peers(String),
}

/// The orbit models a validity warning concerns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Concerns {
    /// Every model (a property of the case).
    Case,
    /// Both secular models (LL2 and RD4).
    Secular,
    /// The 4th-order model alone.
    Rd4,
    /// The N-body model alone.
    Nbody,
    /// The comparison's inputs.
    Comparison,
}

impl Warning {
    /// Which models the warning is about.
    pub fn affects(&self) -> Concerns {
        match self {
            Warning::SlowSecularConvergence { .. }
            | Warning::MassiveCompanion { .. }
            | Warning::HillUnstable { .. }
            | Warning::SpinLeftGyroscopicRegime { .. } => Concerns::Case,
            Warning::NearMeanMotionResonance { .. } => Concerns::Secular,
            Warning::HighEccentricity { .. } | Warning::HighMutualInclination { .. } => {
                Concerns::Rd4
            }
            Warning::LargeTimeStep { .. } => Concerns::Nbody,
            Warning::Peers(_) => Concerns::Comparison,
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::SlowSecularConvergence {
                inner,
                outer,
                apocentre_au,
                pericentre_au,
            } => write!(
                f,
                "the apocentre of \"{inner}\" ({apocentre_au:.5} au) lies beyond the pericentre \
                 of \"{outer}\" ({pericentre_au:.5} au): the secular models' expansion in e \
                 converges slowly here, and the orbits can meet (an N-body run may stop at a \
                 close encounter)"
            ),
            Warning::NearMeanMotionResonance {
                inner,
                outer,
                period_ratio,
                j,
                offset,
            } => write!(
                f,
                "bodies \"{inner}\" and \"{outer}\": period ratio {period_ratio:.4} is {:.1}% \
                 from the {}:{j} mean-motion resonance, whose terms the secular models lack; \
                 compare with model = \"nbody\"",
                100.0 * offset,
                j + 1
            ),
            Warning::HighEccentricity { body, e, limit } => write!(
                f,
                "body \"{body}\": e = {e:.3} > {limit}: the 4th-order secular model (truncation \
                 O(e^6)) is inaccurate here; compare with model = \"nbody\""
            ),
            Warning::HighMutualInclination {
                a,
                b,
                mutual_deg,
                limit_deg,
            } => write!(
                f,
                "bodies \"{a}\" and \"{b}\": mutual inclination {mutual_deg:.1} deg > \
                 {limit_deg} deg: the 4th-order secular model loses accuracy; compare with \
                 model = \"nbody\""
            ),
            Warning::LargeTimeStep {
                dt_days,
                period_days,
                body,
            } => write!(
                f,
                "dt = {dt_days:.4} d is more than a tenth of the innermost orbital period \
                 ({period_days:.4} d, body \"{body}\"): the Wisdom-Holman map loses accuracy \
                 (use <= 1/20)"
            ),
            Warning::MassiveCompanion {
                body,
                mass_ratio,
                limit,
            } => write!(
                f,
                "body \"{body}\": mass {mass_ratio:.3e} of the star's, above {limit:.3e} (13 \
                 Jupiter masses per solar mass): a brown dwarf or a star, far outside the \
                 small-mass expansions of the secular models; is the mass unit right?"
            ),
            Warning::HillUnstable {
                inner,
                outer,
                separation_hill,
            } => write!(
                f,
                "bodies \"{inner}\" and \"{outer}\" are {separation_hill:.2} mutual Hill radii \
                 apart, fewer than 2 sqrt(3): Hill-unstable (Gladman 1993); expect close \
                 encounters, which no secular model describes"
            ),
            Warning::SpinLeftGyroscopicRegime {
                body,
                t_yr,
                rot_period_days,
                ratio,
                limit,
            } => write!(
                f,
                "the tide slowed the spin of \"{body}\" to {rot_period_days:.4} d by t = \
                 {t_yr:.6e} yr, where its precession constant is {ratio:.2e} of the rotation \
                 rate (above {limit:e}, the limit a case is refused at): DISTROT averages the \
                 torque over the rotation, so its obliquity from there on is outside the \
                 model's validity (a fixed J2 makes alpha grow as 1/Omega; dynamic_j2 = true \
                 keeps alpha / Omega near its start)"
            ),
            Warning::Peers(m) => f.write_str(m),
        }
    }
}
