//! The physical system: a star, its bodies, their orbits and spins. Domain types only: no
//! file format here. A system is built by the case reader ([`crate::case`]) or by code:
//!
//! ```
//! use milank::elements::Elements;
//! use milank::system::{BodySpec, Plane, Spin, SpinOrientation, SpinPhysics, SystemSpec};
//! use milank::constants::MEARTH_MSUN;
//!
//! let el = |a_au: f64, e: f64, inc_deg: f64| Elements {
//!     a_au, e, inc: inc_deg.to_radians(), longa: 0.3, varpi: 1.0, mean_anomaly: 0.0,
//! };
//! let mut spec = SystemSpec::new(1.0);
//! spec.add_body(BodySpec::new("inner", 5.0 * MEARTH_MSUN, el(0.5, 0.02, 1.0)));
//! spec.add_body(
//!     BodySpec::new("earthlike", MEARTH_MSUN, el(1.0, 0.03, 2.0))
//!         .with_radius_rearth(1.0)
//!         .with_spin(Spin {
//!             orientation: SpinOrientation::PsiPlusLonga { obliquity_deg: 23.5, psi_plus_longa_deg: 0.0 },
//!             physics: SpinPhysics::new(1.0),
//!         }),
//! );
//! let checked = spec.validate().unwrap();          // ranges, order, crossing orbits
//! assert!(checked.is_empty(), "no warnings for this system");
//! let sys = spec.prepare(Plane::Invariable).unwrap(); // the frame the models run in
//! assert_eq!(sys.bodies.len(), 2);
//! assert!(sys.bodies[1].spin.is_some());
//! ```
//!
//! Two stages:
//! - [`SystemSpec`] (with [`BodySpec`], [`Spin`]): the system as given, in the input frame,
//!   with the spin orientation as the user wrote it; [`SystemSpec::validate`] applies every
//!   range of [`limits`] and the layout rules (order, unique names, orbits that do not cross).
//! - [`System`] (with [`Body`], [`SpinInit`]): the same system rotated into the frame of the run
//!   ([`Plane`]), each spin converted to (obliquity, psi) there: what the orbit models, the spin
//!   solver and the N-body integrator take.
//!
//! Validity of the secular models ([`secular_validity_warnings`]) is a property of the system
//! too: large e or mutual inclination (seed paper Sect. 2.1 and its Appendix: the 4th-order
//! expansion) and near mean-motion resonances, whose terms no secular theory has.

pub mod conventions;
pub mod limits;

pub use conventions::Constants;

use crate::constants::{G_AU3_MSUN_YR2, MOI_DEFAULT, OBLIQUITY_J2000_ARCSEC, REARTH_AU};
use crate::elements::{self, cross, scale, spin_angles, spin_vector, Elements, Rotation, Vec3};
use crate::error::{Error, Result};
use crate::warning::Warning;

/// The reference plane of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Plane {
    /// Rotate everything into the invariable plane (normal to the total orbital angular
    /// momentum), by the smallest rotation (default).
    #[default]
    Invariable,
    /// Use the elements as given.
    Input,
}

impl Plane {
    /// Every plane.
    pub const ALL: [Plane; 2] = [Plane::Invariable, Plane::Input];

    /// The case-file spelling (`[run] plane`).
    pub fn as_str(self) -> &'static str {
        match self {
            Plane::Invariable => "invariable",
            Plane::Input => "input",
        }
    }
}

/// How the spin axis is oriented initially (input frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpinOrientation {
    /// Obliquity (deg) and psi + Omega (deg), in the input frame.
    PsiPlusLonga {
        /// Obliquity, deg, [0, 180].
        obliquity_deg: f64,
        /// psi + Omega, deg.
        psi_plus_longa_deg: f64,
    },
    /// Obliquity (deg) and precession angle psi (deg), in the input frame.
    Psi {
        /// Obliquity, deg, [0, 180].
        obliquity_deg: f64,
        /// Precession angle psi, deg.
        psi_deg: f64,
    },
    /// Spin axis as a J2000 equatorial direction (an IAU pole); the input frame must be the
    /// J2000 ecliptic (true for the DE421 state vectors in `data/`).
    Pole {
        /// Right ascension, deg, [0, 360].
        ra_deg: f64,
        /// Declination, deg, [-90, 90].
        dec_deg: f64,
    },
}

/// The physical settings of a spin (everything but its initial orientation). The one struct
/// that carries the rotation period from the case file to the equations
/// ([`crate::spin::SpinParams::physics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinPhysics {
    /// Sidereal rotation period, days ([`limits::ROT_PERIOD_DAYS`]).
    pub rot_period_days: f64,
    /// C/(M R^2) ([`limits::MOI`]), default [`MOI_DEFAULT`].
    pub moi: f64,
    /// Explicit J2 ([`limits::J2`]); `None`: hydrostatic scaling with rotation (seed paper
    /// Eq. 25), floored at Venus's J2.
    pub j2: Option<f64>,
    /// Fixed axial precession rate replacing R(eps), arcsec/yr (Earth's Moon: 50.290966).
    pub forced_precession_arcsec_yr: Option<f64>,
    /// The forced rate scales as cos(eps)/cos(eps0) (`forced_precession_scaling =
    /// "cos_obliquity"`); false: constant (the seed paper's choice).
    pub forced_precession_cos_scaling: bool,
    /// The constants profile of the hydrostatic J2 scaling ([`conventions`]; `[run]
    /// constants`), default the paper's.
    pub constants: Constants,
}

impl SpinPhysics {
    /// A rotation period (days) with every other setting at its default: C/MR^2 = 0.33,
    /// hydrostatic J2, no forced precession.
    pub fn new(rot_period_days: f64) -> Self {
        SpinPhysics {
            rot_period_days,
            moi: MOI_DEFAULT,
            j2: None,
            forced_precession_arcsec_yr: None,
            forced_precession_cos_scaling: false,
            constants: Constants::Paper,
        }
    }

    /// The same physics at another rotation period (an explicit J2 stays; otherwise J2
    /// follows the rotation, seed paper Eq. 25).
    pub fn with_rot_period(mut self, rot_period_days: f64) -> Self {
        self.rot_period_days = rot_period_days;
        self
    }

    /// The natural (bulge-torque) physics: the same without a forced precession rate, as
    /// Cassini states and precession constants need.
    pub fn natural(mut self) -> Self {
        self.forced_precession_arcsec_yr = None;
        self.forced_precession_cos_scaling = false;
        self
    }

    /// Checks every field against [`limits`]; `key` prefixes the key names in errors.
    pub fn validate(&self, key: &str) -> Result<()> {
        limits::ROT_PERIOD_DAYS.check(key, "rot_period_days", self.rot_period_days)?;
        limits::MOI.check(key, "moi", self.moi)?;
        if let Some(j2) = self.j2 {
            limits::J2.check(key, "j2", j2)?;
        }
        if let Some(f) = self.forced_precession_arcsec_yr {
            limits::FINITE.check(key, "forced_precession_arcsec_yr", f)?;
        } else if self.forced_precession_cos_scaling {
            return Err(Error::Invalid {
                key: limits::join(key, "forced_precession_scaling"),
                message: "needs forced_precession_arcsec_yr".into(),
            });
        }
        Ok(())
    }
}

/// A spin: initial orientation and physics.
#[derive(Debug, Clone, PartialEq)]
pub struct Spin {
    /// Initial orientation, input frame.
    pub orientation: SpinOrientation,
    /// Physical settings.
    pub physics: SpinPhysics,
}

/// A body as given (input frame).
#[derive(Debug, Clone, PartialEq)]
pub struct BodySpec {
    /// Name (1-64 characters of A-Z a-z 0-9 - _ . +; it names output files).
    pub name: String,
    /// Mass, Msun (> 0).
    pub mass_msun: f64,
    /// Elements in the input frame (heliocentric osculating ones for a state-vector body).
    pub elements: Elements,
    /// Barycentric position (au) and velocity (au/yr) when the body comes from state vectors.
    pub state: Option<(Vec3, Vec3)>,
    /// Semi-major axis for the secular models (e.g. mean instead of osculating), au.
    pub secular_a_au: Option<f64>,
    /// GR apsidal precession (secular models) and potential (N-body) for this body.
    pub gr: bool,
    /// Radius, Earth radii (needed by a spin).
    pub radius_rearth: Option<f64>,
    /// Stellar flux at the body's semi-major axis, W/m^2 (for insolation; default from the
    /// star's luminosity).
    pub flux_w_m2: Option<f64>,
    /// The spin, if its obliquity evolves.
    pub spin: Option<Spin>,
}

impl BodySpec {
    /// A body on `elements` (input frame), no GR, no radius, no spin.
    pub fn new(name: &str, mass_msun: f64, elements: Elements) -> Self {
        BodySpec {
            name: name.to_string(),
            mass_msun,
            elements,
            state: None,
            secular_a_au: None,
            gr: false,
            radius_rearth: None,
            flux_w_m2: None,
            spin: None,
        }
    }

    /// Sets the radius, Earth radii.
    pub fn with_radius_rearth(mut self, r: f64) -> Self {
        self.radius_rearth = Some(r);
        self
    }

    /// Sets GR on or off.
    pub fn with_gr(mut self, gr: bool) -> Self {
        self.gr = gr;
        self
    }

    /// Gives the body a spin.
    pub fn with_spin(mut self, spin: Spin) -> Self {
        self.spin = Some(spin);
        self
    }

    /// The key prefix of this body in messages, `body "NAME"`.
    pub fn key(&self) -> String {
        format!("body \"{}\"", self.name)
    }
}

/// A system as given: star and bodies in the input frame, innermost first.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemSpec {
    /// Mass of the star, Msun.
    pub star_mass_msun: f64,
    /// Barycentric state of the star (au, au/yr) for a state-vector system.
    pub star_state: Option<(Vec3, Vec3)>,
    /// Luminosity of the star, solar units (for insolation).
    pub star_luminosity_lsun: Option<f64>,
    /// Bodies, innermost first.
    pub bodies: Vec<BodySpec>,
}

/// The break-up rotation period of a planet of `mass_msun` and radius `radius_au`, days:
/// `2 pi sqrt(R^3 / (G m))`, where gravity at the equator no longer holds the surface
/// (no rigid planet spins faster). The one definition used by the check of a case's spins at
/// [`SystemSpec::check_plausible`] and by the spin model's check of every rotation period
/// (`crate::spin::SpinParams::check_rotation`).
pub fn breakup_period_days(mass_msun: f64, radius_au: f64) -> f64 {
    std::f64::consts::TAU
        * (radius_au.powi(3) / (G_AU3_MSUN_YR2 * mass_msun)).sqrt()
        * crate::constants::DAYS_PER_YEAR
}

/// Checks a body name: 1-64 characters from A-Z a-z 0-9 - _ . +, not starting with '.'.
/// `key` names it in the error.
pub fn validate_name(key: &str, name: &str) -> Result<()> {
    if name.is_empty()
        || name.len() > 64
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | '+'))
        || name.starts_with('.')
    {
        return Err(Error::Invalid {
            key: key.to_string(),
            message: format!(
                "\"{name}\" is not a valid body name: 1-64 characters from A-Z a-z 0-9 - _ . + \
                 (it names the output file), not starting with '.'"
            ),
        });
    }
    Ok(())
}

impl SystemSpec {
    /// A star of `star_mass_msun` with no bodies yet.
    pub fn new(star_mass_msun: f64) -> Self {
        SystemSpec {
            star_mass_msun,
            star_state: None,
            star_luminosity_lsun: None,
            bodies: Vec::new(),
        }
    }

    /// Adds a body (keep them innermost first).
    pub fn add_body(&mut self, body: BodySpec) -> &mut Self {
        self.bodies.push(body);
        self
    }

    /// Checks every value against [`limits`] and the layout (at least one body, unique
    /// names, innermost first, orbits that do not cross), and returns the warnings of the
    /// layout (an apocentre beyond the next pericentre). The case reader checks each key as
    /// it reads it with the same [`limits`]; this is the check of a system built in code, and
    /// [`SystemSpec::prepare`] runs it too.
    pub fn validate(&self) -> Result<Vec<Warning>> {
        limits::STAR_MASS_MSUN.check("star", "mass_msun", self.star_mass_msun)?;
        if let Some(l) = self.star_luminosity_lsun {
            limits::LUMINOSITY_LSUN.check("star", "luminosity_lsun", l)?;
        }
        for b in &self.bodies {
            let k = b.key();
            validate_name(&limits::join(&k, "name"), &b.name)?;
            limits::MASS.check(&k, "mass_msun", b.mass_msun)?;
            let el = &b.elements;
            limits::A_AU.check(&k, "a_au", el.a_au)?;
            limits::E.check(&k, "e", el.e)?;
            limits::INC_DEG.check(&k, "inc_deg", el.inc.to_degrees())?;
            limits::FINITE.check(&k, "longa_deg", el.longa)?;
            limits::FINITE.check(&k, "varpi_deg", el.varpi)?;
            limits::FINITE.check(&k, "mean_anomaly_deg", el.mean_anomaly)?;
            if let Some(a) = b.secular_a_au {
                limits::A_AU.check(&k, "a_au", a)?;
            }
            if let Some(r) = b.radius_rearth {
                limits::RADIUS_REARTH.check(&k, "radius_rearth", r)?;
            }
            if let Some(f) = b.flux_w_m2 {
                limits::FLUX_W_M2.check(&k, "flux_w_m2", f)?;
            }
            if let Some(s) = &b.spin {
                let sk = limits::join(&k, "spin");
                if b.radius_rearth.is_none() {
                    return Err(Error::Invalid {
                        key: sk,
                        message: "a body with a spin needs radius_rearth (> 0, Earth radii) for \
                                  its J2"
                            .into(),
                    });
                }
                match s.orientation {
                    SpinOrientation::PsiPlusLonga {
                        obliquity_deg,
                        psi_plus_longa_deg,
                    } => {
                        limits::OBLIQUITY_DEG.check(&sk, "obliquity_deg", obliquity_deg)?;
                        limits::FINITE.check(&sk, "psi_plus_longa_deg", psi_plus_longa_deg)?;
                    }
                    SpinOrientation::Psi {
                        obliquity_deg,
                        psi_deg,
                    } => {
                        limits::OBLIQUITY_DEG.check(&sk, "obliquity_deg", obliquity_deg)?;
                        limits::FINITE.check(&sk, "precession_angle_deg", psi_deg)?;
                    }
                    SpinOrientation::Pole { ra_deg, dec_deg } => {
                        limits::POLE_RA_DEG.check(&sk, "pole_ra_deg", ra_deg)?;
                        limits::POLE_DEC_DEG.check(&sk, "pole_dec_deg", dec_deg)?;
                    }
                }
                s.physics.validate(&sk)?;
            }
        }
        self.check_layout()
    }

    /// The layout rules: at least one body, unique names, innermost first (by semi-major
    /// axis), orbits that do not cross; returns the layout's warnings.
    pub fn check_layout(&self) -> Result<Vec<Warning>> {
        if self.bodies.len() > MAX_BODIES {
            return Err(Error::Invalid {
                key: "body".into(),
                message: format!(
                    "{} bodies: at most {MAX_BODIES} (the Laplace-Lagrange solution costs N^3: \
                     ~10 s and 0.3 GB at 2000 bodies, hours beyond; thousands of bodies are a \
                     disc, outside the secular theory of planets)",
                    self.bodies.len()
                ),
            });
        }
        if self.bodies.is_empty() {
            return Err(Error::Invalid {
                key: "body".into(),
                message: "no bodies: give at least one [[body]] table".into(),
            });
        }
        for i in 0..self.bodies.len() {
            for j in 0..i {
                // Compared ignoring case: each name is a file name (`<name>.csv`), and
                // `b.csv` and `B.csv` are one file on macOS's and Windows's file systems.
                if self.bodies[i]
                    .name
                    .eq_ignore_ascii_case(&self.bodies[j].name)
                {
                    let message = if self.bodies[i].name == self.bodies[j].name {
                        "two bodies have this name; names must be unique".to_string()
                    } else {
                        format!(
                            "\"{}\" and \"{}\" differ only in case; names must be unique \
                             ignoring case (each names an output file, and case-insensitive \
                             file systems hold one file for both)",
                            self.bodies[j].name, self.bodies[i].name
                        )
                    };
                    return Err(Error::Invalid {
                        key: format!("{}.name", self.bodies[i].key()),
                        message,
                    });
                }
            }
        }
        for w in self.bodies.windows(2) {
            if w[1].elements.a_au <= w[0].elements.a_au {
                return Err(Error::Invalid {
                    key: format!("{}.a_au", w[1].key()),
                    message: format!(
                        "bodies must be listed innermost first: a = {} au is not beyond the \
                         previous body \"{}\" (a = {} au)",
                        w[1].elements.a_au, w[0].name, w[0].elements.a_au
                    ),
                });
            }
        }
        let mut warnings = check_crossing(&self.bodies)?;
        warnings.extend(self.check_plausible()?);
        Ok(warnings)
    }

    /// Physics that makes no sense for a planetary system is refused; physics that makes a
    /// long run doubtful is warned about (before any integration):
    /// - a body as massive as the star or more: refused (not a star with planets);
    /// - a body above [`MASSIVE_COMPANION_RATIO`] of the star's mass (13 Jupiter masses for a
    ///   solar-mass star, the deuterium-burning limit): warned (a brown dwarf or a star, far
    ///   outside the small-mass expansions of the secular models);
    /// - neighbours closer than one mutual Hill radius: refused (they are in a close
    ///   encounter); closer than 2 sqrt(3) mutual Hill radii: warned (Hill-unstable by
    ///   Gladman's 1993 criterion for two planets on circular orbits);
    /// - a spin faster than break-up (P < 2 pi sqrt(R^3 / (G m))): refused (no rigid planet
    ///   holds together, and the hydrostatic J2 of seed paper Eq. 25 grows without bound).
    pub fn check_plausible(&self) -> Result<Vec<Warning>> {
        let ms = self.star_mass_msun;
        let mut w = Vec::new();
        for b in &self.bodies {
            let ratio = b.mass_msun / ms;
            if ratio >= 1.0 {
                return Err(Error::Invalid {
                    key: format!("{}.mass", b.key()),
                    message: format!(
                        "{} Msun is not below the star's mass ({ms} Msun): milank models \
                         planets around a star",
                        b.mass_msun
                    ),
                });
            }
            if ratio > MASSIVE_COMPANION_RATIO {
                w.push(Warning::MassiveCompanion {
                    body: b.name.clone(),
                    mass_ratio: ratio,
                    limit: MASSIVE_COMPANION_RATIO,
                });
            }
            if let (Some(s), Some(r)) = (&b.spin, b.radius_rearth) {
                let breakup_days = breakup_period_days(b.mass_msun, r * REARTH_AU);
                if s.physics.rot_period_days < breakup_days {
                    return Err(Error::Invalid {
                        key: format!("{}.spin.rot_period_days", b.key()),
                        message: format!(
                            "{} d is faster than break-up ({breakup_days:.4} d for this mass \
                             and radius): no rigid planet spins that fast",
                            s.physics.rot_period_days
                        ),
                    });
                }
            }
        }
        for pair in self.bodies.windows(2) {
            let (a1, a2) = (pair[0].elements.a_au, pair[1].elements.a_au);
            let rh =
                ((pair[0].mass_msun + pair[1].mass_msun) / (3.0 * ms)).cbrt() * 0.5 * (a1 + a2);
            let sep = (a2 - a1) / rh;
            if sep < 1.0 {
                return Err(Error::Invalid {
                    key: format!("{}.a_au", pair[1].key()),
                    message: format!(
                        "\"{}\" and \"{}\" are {sep:.2} mutual Hill radii apart: closer than \
                         one, they are in a close encounter, not on secular orbits",
                        pair[0].name, pair[1].name
                    ),
                });
            }
            if sep < HILL_STABLE_SEPARATION {
                w.push(Warning::HillUnstable {
                    inner: pair[0].name.clone(),
                    outer: pair[1].name.clone(),
                    separation_hill: sep,
                });
            }
        }
        Ok(w)
    }

    /// The system in the frame of the run, spins converted to (obliquity, psi) there. Runs
    /// [`SystemSpec::validate`] first.
    pub fn prepare(&self, plane: Plane) -> Result<System> {
        self.validate()?;
        self.prepare_unchecked(plane)
    }

    /// [`SystemSpec::prepare`] without the checks, for a spec that has passed them (the case
    /// reader checks each key as it reads it).
    pub fn prepare_unchecked(&self, plane: Plane) -> Result<System> {
        let ms = self.star_mass_msun;
        let mu = |m: f64| G_AU3_MSUN_YR2 * (ms + m);
        let rotation = match plane {
            Plane::Invariable => Rotation::to_plane_normal(self.angular_momentum()),
            Plane::Input => Rotation::IDENTITY,
        };
        let eq_to_ecl =
            Rotation::frame_about_x(OBLIQUITY_J2000_ARCSEC / crate::constants::ARCSEC_PER_RAD);
        let mut bodies = Vec::with_capacity(self.bodies.len());
        for b in &self.bodies {
            let m = mu(b.mass_msun);
            let (r, v) = elements::to_state(m, &b.elements);
            let (r2, v2) = (rotation.apply(r), rotation.apply(v));
            let mut el = elements::from_state(m, r2, v2).ok_or_else(|| Error::Physics {
                context: b.key(),
                message: "the orbit is not a bound ellipse after rotation".into(),
            })?;
            if let Some(a) = b.secular_a_au {
                el.a_au = a;
            }
            let spin = b.spin.as_ref().map(|s| {
                let s_in = match s.orientation {
                    SpinOrientation::PsiPlusLonga {
                        obliquity_deg,
                        psi_plus_longa_deg,
                    } => spin_vector(
                        obliquity_deg.to_radians(),
                        psi_plus_longa_deg.to_radians() - b.elements.longa,
                        b.elements.inc,
                        b.elements.longa,
                    ),
                    SpinOrientation::Psi {
                        obliquity_deg,
                        psi_deg,
                    } => spin_vector(
                        obliquity_deg.to_radians(),
                        psi_deg.to_radians(),
                        b.elements.inc,
                        b.elements.longa,
                    ),
                    SpinOrientation::Pole { ra_deg, dec_deg } => {
                        let (ra, dec) = (ra_deg.to_radians(), dec_deg.to_radians());
                        let eq = [dec.cos() * ra.cos(), dec.cos() * ra.sin(), dec.sin()];
                        eq_to_ecl.apply(eq)
                    }
                };
                let s_out = rotation.apply(s_in);
                let (obliquity, psi) = spin_angles(s_out, el.inc, el.longa);
                SpinInit {
                    obliquity,
                    psi,
                    physics: s.physics,
                }
            });
            bodies.push(Body {
                name: b.name.clone(),
                mass_msun: b.mass_msun,
                elements: el,
                state: b.state.map(|(r, v)| (rotation.apply(r), rotation.apply(v))),
                gr: b.gr,
                radius_au: b.radius_rearth.map(|r| r * REARTH_AU),
                flux_w_m2: b.flux_w_m2,
                spin,
            });
        }
        Ok(System {
            star_mass_msun: ms,
            star_state: self
                .star_state
                .map(|(r, v)| (rotation.apply(r), rotation.apply(v))),
            star_luminosity_lsun: self.star_luminosity_lsun,
            bodies,
            rotation,
        })
    }

    /// Total orbital angular momentum in the input frame (Msun au^2/yr): from the barycentric
    /// states when every body has one, else from the elements.
    pub fn angular_momentum(&self) -> Vec3 {
        let ms = self.star_mass_msun;
        if let (Some((rs, vs)), true) = (
            self.star_state,
            self.bodies.iter().all(|b| b.state.is_some()),
        ) {
            let mut l = scale(cross(rs, vs), ms);
            for b in &self.bodies {
                let (r, v) = b.state.expect("checked above");
                l = elements::add(l, scale(cross(r, v), b.mass_msun));
            }
            l
        } else {
            let mut l = [0.0; 3];
            for b in &self.bodies {
                let el = &b.elements;
                let mu = G_AU3_MSUN_YR2 * (ms + b.mass_msun);
                let g = b.mass_msun * (mu * el.a_au * (1.0 - el.e * el.e)).sqrt();
                l = elements::add(l, scale(el.normal(), g));
            }
            l
        }
    }
}

/// Refuses orbits that cross in projection onto the reference plane (the radius of the
/// outer orbit falls below the inner one's at some longitude), and warns where the secular
/// expansions lose validity (apocentre of one beyond the pericentre of the next).
fn check_crossing(bodies: &[BodySpec]) -> Result<Vec<Warning>> {
    const N_LON: usize = 3600;
    let radius = |el: &Elements, lon: f64| {
        let f = lon - el.varpi;
        el.a_au * (1.0 - el.e * el.e) / (1.0 + el.e * f.cos())
    };
    let mut warnings = Vec::new();
    for i in 0..bodies.len() {
        for j in (i + 1)..bodies.len() {
            let (bi, bj) = (&bodies[i], &bodies[j]);
            let (ei, ej) = (&bi.elements, &bj.elements);
            let (inner, outer, ni, no) = if ei.a_au < ej.a_au {
                (ei, ej, &bi.name, &bj.name)
            } else {
                (ej, ei, &bj.name, &bi.name)
            };
            // Radial ranges that do not overlap cannot cross (most pairs of a large system).
            if inner.a_au * (1.0 + inner.e) < outer.a_au * (1.0 - outer.e) {
                continue;
            }
            let mut min_gap = f64::INFINITY;
            for s in 0..N_LON {
                let lon = s as f64 * std::f64::consts::TAU / N_LON as f64;
                min_gap = min_gap.min(radius(outer, lon) - radius(inner, lon));
            }
            if min_gap <= 0.0 {
                return Err(Error::Invalid {
                    key: format!("body \"{no}\".e"),
                    message: format!(
                        "the orbits of \"{ni}\" (a = {} au, e = {}) and \"{no}\" (a = {} au, e = {}) \
                         cross: reduce the eccentricities so that the outer orbit stays outside \
                         the inner one at every longitude",
                        inner.a_au, inner.e, outer.a_au, outer.e
                    ),
                });
            }
            if j == i + 1 && inner.a_au * (1.0 + inner.e) >= outer.a_au * (1.0 - outer.e) {
                warnings.push(Warning::SlowSecularConvergence {
                    inner: ni.clone(),
                    outer: no.clone(),
                    apocentre_au: inner.a_au * (1.0 + inner.e),
                    pericentre_au: outer.a_au * (1.0 - outer.e),
                });
            }
        }
    }
    Ok(warnings)
}

/// A spin ready for the models: angles in the run's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinInit {
    /// Obliquity, rad.
    pub obliquity: f64,
    /// Precession angle psi, rad.
    pub psi: f64,
    /// Physical settings.
    pub physics: SpinPhysics,
}

/// A body in the run's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Mass, Msun.
    pub mass_msun: f64,
    /// Elements in the run's frame (the secular models use these; `a_au` includes any
    /// `a_au` override of a state-vector case).
    pub elements: Elements,
    /// Barycentric state (au, au/yr) in the run's frame, for a state-vector system.
    pub state: Option<(Vec3, Vec3)>,
    /// GR for this body.
    pub gr: bool,
    /// Radius, au.
    pub radius_au: Option<f64>,
    /// Stellar flux at the semi-major axis, W/m^2, if given.
    pub flux_w_m2: Option<f64>,
    /// The spin, if any.
    pub spin: Option<SpinInit>,
}

/// Most bodies a system may hold. The eigen-solution of the Laplace-Lagrange matrices is
/// O(N^3) in time and O(N^2) in memory: measured with `milank eigen` on one core of a
/// 2-core AMD EPYC, 1000 bodies take 1.7 s and 83 MB, 2000 take 10.7 s and 340 MB, and
/// 10,000 took over 2 min and 3.2 GB (issue 23, item 14).
pub const MAX_BODIES: usize = 2000;

/// The system the models run, in the frame chosen by [`Plane`].
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// Mass of the star, Msun.
    pub star_mass_msun: f64,
    /// Barycentric state of the star (au, au/yr), for a state-vector system.
    pub star_state: Option<(Vec3, Vec3)>,
    /// Luminosity of the star, solar units, if given.
    pub star_luminosity_lsun: Option<f64>,
    /// Bodies, innermost first.
    pub bodies: Vec<Body>,
    /// Rotation from the input frame to the run's frame.
    pub rotation: Rotation,
}

/// Which lookup of a body failed ([`System::spin_body`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BodyLookup {
    /// No body of that name.
    NoSuchBody,
    /// The body has no spin.
    NoSpin,
}

/// What the insolation of a body needs from its system: the stellar flux at its initial
/// semi-major axis and the length of its year. A run records it in `summary.json`
/// (`derived.illumination`), so that `milank insolation RUN_DIR` needs nothing outside the run
/// directory ([`crate::io::run_output::read_illumination`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Illumination {
    /// The initial semi-major axis, au.
    pub a0_au: f64,
    /// The stellar flux at `a0_au`, W/m^2 (None when neither the body's `flux_w_m2` nor the
    /// star's luminosity is known).
    pub flux_w_m2_at_a0: Option<f64>,
    /// The body's orbital period at `a0_au` (two-body), in s.
    pub year_s: f64,
}

impl Illumination {
    /// The flux at semi-major axis `a_au`: the inverse-square law from `a0_au`.
    pub fn flux_at_w_m2(&self, a_au: f64) -> Option<f64> {
        self.flux_w_m2_at_a0
            .map(|f| f * (self.a0_au / a_au).powi(2))
    }
}

impl System {
    /// The stellar flux at body `i`'s semi-major axis `a_au`, W/m^2: its `flux_w_m2` (given
    /// at its initial a, scaled by (a0/a)^2), else the solar constant times the star's
    /// luminosity over a^2 (None when neither is known).
    pub fn flux_at_w_m2(&self, i: usize, a_au: f64) -> Option<f64> {
        self.illumination(i).flux_at_w_m2(a_au)
    }

    /// Body `i`'s [`Illumination`]: flux at its initial semi-major axis (its `flux_w_m2`,
    /// else the solar constant times the star's luminosity over a^2) and its year.
    pub fn illumination(&self, i: usize) -> Illumination {
        let b = &self.bodies[i];
        let a0 = b.elements.a_au;
        let flux = match (b.flux_w_m2, self.star_luminosity_lsun) {
            (Some(f), _) => Some(f),
            (None, Some(l)) => Some(crate::constants::SOLAR_CONSTANT_W_M2 * l / (a0 * a0)),
            _ => None,
        };
        Illumination {
            a0_au: a0,
            flux_w_m2_at_a0: flux,
            year_s: self.period_s(i),
        }
    }

    /// Orbital period of body `i` about the star, s (two-body; [`System::period_yr`] in
    /// seconds of the Julian year, [`crate::constants::DAYS_PER_YEAR`] days of 86400 s).
    pub fn period_s(&self, i: usize) -> f64 {
        self.period_yr(i) * crate::constants::DAYS_PER_YEAR * 86400.0
    }

    /// G (M* + m) of body `i`, au^3/yr^2.
    pub fn mu(&self, i: usize) -> f64 {
        G_AU3_MSUN_YR2 * (self.star_mass_msun + self.bodies[i].mass_msun)
    }

    /// Index of a body by name.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Orbital period of body `i` about the star, yr (two-body, from its semi-major axis).
    pub fn period_yr(&self, i: usize) -> f64 {
        let a = self.bodies[i].elements.a_au;
        std::f64::consts::TAU / (self.mu(i) / (a * a * a)).sqrt()
    }

    /// The names of the bodies, comma separated (for messages).
    pub fn body_names(&self) -> String {
        self.bodies
            .iter()
            .map(|b| b.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The index of body `name`, which must have a spin (its radius, mass and C/MR^2 set
    /// the precession constant).
    pub fn spin_body(&self, name: &str) -> Result<usize> {
        let j = self.index_of(name).ok_or_else(|| Error::NoSuchBody {
            name: name.to_string(),
            known: self.body_names(),
            need_spin: true,
        })?;
        if self.bodies[j].spin.is_none() {
            return Err(Error::NoSpin {
                name: name.to_string(),
            });
        }
        Ok(j)
    }

    /// The index of body `name` (any body).
    pub fn body(&self, name: &str) -> Result<usize> {
        self.index_of(name).ok_or_else(|| Error::NoSuchBody {
            name: name.to_string(),
            known: self.body_names(),
            need_spin: false,
        })
    }
}

/// Mass ratio to the star above which a body is warned about (13 Jupiter masses per solar
/// mass: the deuterium-burning limit, Spiegel et al. 2011).
pub const MASSIVE_COMPANION_RATIO: f64 = 13.0 * crate::constants::MJUP_MSUN;
/// Separation of neighbours, in mutual Hill radii, below which they are warned about:
/// 2 sqrt(3), Gladman (1993, Icarus 106, 247).
pub const HILL_STABLE_SEPARATION: f64 = 3.464_101_615_137_754_6;

/// RD4's eccentricity limit: above it the 4th-order expansion (truncation O(e^6)) is
/// inaccurate (seed paper Sect. 2.1).
pub const RD4_E_MAX: f64 = 0.3;
/// RD4's mutual-inclination limit, deg.
pub const RD4_MUTUAL_INC_MAX_DEG: f64 = 20.0;
/// Neighbours within this fraction of a first-order commensurability (j+1):j are warned about.
pub const MMR_CLOSENESS: f64 = 0.03;

/// Warnings for a system outside the secular models' range of validity: e >
/// [`RD4_E_MAX`], mutual inclination > [`RD4_MUTUAL_INC_MAX_DEG`] (RD4's expansion), and
/// neighbours within [`MMR_CLOSENESS`] of a first-order mean-motion commensurability
/// (j+1):j, j = 1..5, whose resonant terms no secular model has (at small e they act like 1/e
/// on the apse: Kepler-62 c and d, 2% from 3:2, are an example). Each warning says which
/// models it concerns ([`Warning::affects`]).
pub fn secular_validity_warnings(sys: &System) -> Vec<Warning> {
    let mut w = Vec::new();
    for pair in sys.bodies.windows(2) {
        let period =
            |b: &Body| b.elements.a_au.powf(1.5) / (sys.star_mass_msun + b.mass_msun).sqrt();
        let ratio = period(&pair[1]) / period(&pair[0]);
        for j in 1..=5u32 {
            let res = (j + 1) as f64 / j as f64;
            let off = ratio / res - 1.0;
            if off.abs() < MMR_CLOSENESS {
                w.push(Warning::NearMeanMotionResonance {
                    inner: pair[0].name.clone(),
                    outer: pair[1].name.clone(),
                    period_ratio: ratio,
                    j,
                    offset: off.abs(),
                });
            }
        }
    }
    for b in &sys.bodies {
        if b.elements.e > RD4_E_MAX {
            w.push(Warning::HighEccentricity {
                body: b.name.clone(),
                e: b.elements.e,
                limit: RD4_E_MAX,
            });
        }
    }
    for i in 0..sys.bodies.len() {
        for j in (i + 1)..sys.bodies.len() {
            let ni = sys.bodies[i].elements.normal();
            let nj = sys.bodies[j].elements.normal();
            let mutual = crate::elements::dot(ni, nj)
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees();
            if mutual > RD4_MUTUAL_INC_MAX_DEG {
                w.push(Warning::HighMutualInclination {
                    a: sys.bodies[i].name.clone(),
                    b: sys.bodies[j].name.clone(),
                    mutual_deg: mutual,
                    limit_deg: RD4_MUTUAL_INC_MAX_DEG,
                });
            }
        }
    }
    w
}
