//! `[[body]]` and `[body.spin]` tables of an element case.

use super::reader::{Ctx, Table};
use crate::elements::Elements;
use crate::error::Result;
use crate::system::{
    limits, validate_name, BodySpec, Constants, Spin, SpinOrientation, SpinPhysics,
};

pub(crate) const BODY_KEYS: &str =
    "name, mass_mearth | mass_mjup | mass_msun, a_au, e, inc_deg, longa_deg, \
varpi_deg, mean_anomaly_deg, gr, radius_rearth, flux_w_m2, spin";
pub(crate) const STATE_BODY_KEYS: &str = "name, row, gr, a_au, radius_rearth, flux_w_m2, spin";
pub(crate) const SPIN_KEYS: &str =
    "obliquity_deg, rot_period_days, psi_plus_longa_deg | precession_angle_deg | \
pole_ra_deg + pole_dec_deg, moi, j2, forced_precession_arcsec_yr, forced_precession_scaling";
pub(crate) const RUN_KEYS: &str =
    "model, years, output_years, plane, tolerance, constants, dt_days, elements, filter_years, nbody_output, \
nbody_map";

pub(crate) fn parse_spin(
    t: &mut Table,
    body_has_radius: bool,
    constants: Constants,
) -> Result<Option<Spin>> {
    let Some(st) = t.opt_table("spin")? else {
        return Ok(None);
    };
    if !body_has_radius {
        return Err(t.err(
            "spin",
            "a body with a spin needs radius_rearth (> 0, Earth radii) for its J2",
        ));
    }
    let mut s = Table::new(t.ctx, t.key("spin"), st);
    let orientation = parse_orientation(&mut s)?;
    let physics = parse_physics(&mut s, constants)?;
    s.finish(SPIN_KEYS)?;
    Ok(Some(Spin {
        orientation,
        physics,
    }))
}

/// The spin axis of `[body.spin]`: a pole (RA, Dec), or an obliquity with one of the two
/// precession angles.
fn parse_orientation(s: &mut Table) -> Result<SpinOrientation> {
    let has_pole = s.has("pole_ra_deg") || s.has("pole_dec_deg");
    let orientation = if has_pole {
        if s.has("obliquity_deg") || s.has("psi_plus_longa_deg") || s.has("precession_angle_deg") {
            return Err(s.err(
                "pole_ra_deg",
                "give either pole_ra_deg + pole_dec_deg, or obliquity_deg with one of \
                 psi_plus_longa_deg / precession_angle_deg, not both",
            ));
        }
        let ra = s.req_f64("pole_ra_deg", "degrees, [0, 360]")?;
        s.check("pole_ra_deg", ra, &limits::POLE_RA_DEG)?;
        let dec = s.req_f64("pole_dec_deg", "degrees, [-90, 90]")?;
        s.check("pole_dec_deg", dec, &limits::POLE_DEC_DEG)?;
        SpinOrientation::Pole {
            ra_deg: ra,
            dec_deg: dec,
        }
    } else {
        let obl = s.req_f64("obliquity_deg", "degrees, [0, 180]")?;
        s.check("obliquity_deg", obl, &limits::OBLIQUITY_DEG)?;
        let a = s.opt_f64("psi_plus_longa_deg")?;
        let b = s.opt_f64("precession_angle_deg")?;
        match (a, b) {
            (Some(x), None) => SpinOrientation::PsiPlusLonga {
                obliquity_deg: obl,
                psi_plus_longa_deg: x,
            },
            (None, Some(x)) => SpinOrientation::Psi {
                obliquity_deg: obl,
                psi_deg: x,
            },
            (Some(_), Some(_)) => {
                return Err(s.err(
                    "psi_plus_longa_deg",
                    "give exactly one of psi_plus_longa_deg and precession_angle_deg, not both",
                ))
            }
            (None, None) => {
                return Err(s.err(
                    "psi_plus_longa_deg",
                    "missing: give exactly one of psi_plus_longa_deg and precession_angle_deg \
                     (degrees), or pole_ra_deg + pole_dec_deg",
                ))
            }
        }
    };
    Ok(orientation)
}

/// The spin physics of `[body.spin]`: rotation period, C/MR^2, J2 and forced precession.
fn parse_physics(s: &mut Table, constants: Constants) -> Result<SpinPhysics> {
    let rot = s.req_f64("rot_period_days", "days, > 0")?;
    s.check("rot_period_days", rot, &limits::ROT_PERIOD_DAYS)?;
    let defaults = SpinPhysics::new(rot);
    let moi = s.opt_f64("moi")?.unwrap_or(defaults.moi);
    s.check("moi", moi, &limits::MOI)?;
    let j2 = s.opt_f64("j2")?;
    if let Some(j) = j2 {
        s.check("j2", j, &limits::J2)?;
    }
    let forced = s.opt_f64("forced_precession_arcsec_yr")?;
    let cos_scaling = match s.opt_str("forced_precession_scaling")? {
        None | Some("constant") => false,
        Some("cos_obliquity") => true,
        Some(x) => {
            return Err(s.err(
                "forced_precession_scaling",
                format!("\"{x}\" is not one of \"constant\", \"cos_obliquity\""),
            ))
        }
    };
    if cos_scaling && forced.is_none() {
        return Err(s.err(
            "forced_precession_scaling",
            "needs forced_precession_arcsec_yr",
        ));
    }
    Ok(SpinPhysics {
        rot_period_days: rot,
        moi,
        j2,
        forced_precession_arcsec_yr: forced,
        forced_precession_cos_scaling: cos_scaling,
        constants,
    })
}

pub(crate) fn parse_mass(t: &mut Table, constants: Constants) -> Result<f64> {
    let opts = [
        ("mass_mearth", constants.mearth_msun()),
        ("mass_mjup", constants.mjup_msun()),
        ("mass_msun", 1.0),
    ];
    let given: Vec<_> = opts.iter().filter(|(k, _)| t.has(k)).collect();
    match given.len() {
        0 => Err(t.err(
            "mass_mearth",
            "missing: give exactly one of mass_mearth, mass_mjup, mass_msun (> 0)",
        )),
        1 => {
            let (k, f) = *given[0];
            let m = t.req_f64(k, "> 0")?;
            t.check(k, m, &limits::MASS)?;
            Ok(m * f)
        }
        _ => Err(t.err(
            given[1].0,
            "give exactly one of mass_mearth, mass_mjup, mass_msun",
        )),
    }
}

/// One `[[body]]` table; masses in Earth or Jupiter masses and the hydrostatic J2 use the
/// case's `constants` profile.
pub(crate) fn read_element_body(
    ctx: &Ctx,
    i: usize,
    bt: &toml::Table,
    constants: Constants,
) -> Result<BodySpec> {
    let label = match bt.get("name") {
        Some(toml::Value::String(s)) => format!("body \"{s}\""),
        _ => format!("body[{i}]"),
    };
    let mut t = Table::new(ctx, label, bt);
    let name = t.req_str("name")?.to_string();
    validate_name(&t.key("name"), &name).map_err(|e| e.in_file(t.ctx.file))?;
    let mass_msun = parse_mass(&mut t, constants)?;
    let a = t.req_f64("a_au", "au, > 0")?;
    t.check("a_au", a, &limits::A_AU)?;
    let e = t.req_f64("e", "[0, 1)")?;
    t.check("e", e, &limits::E)?;
    let inc = t.req_f64("inc_deg", "degrees, [0, 180]")?;
    t.check("inc_deg", inc, &limits::INC_DEG)?;
    let longa = t.req_f64("longa_deg", "degrees")?;
    let varpi = t.req_f64("varpi_deg", "degrees")?;
    let ma = t.opt_f64("mean_anomaly_deg")?.unwrap_or(0.0);
    let gr = t.opt_bool("gr")?.unwrap_or(false);
    let radius = t.opt_f64("radius_rearth")?;
    if let Some(r) = radius {
        t.check("radius_rearth", r, &limits::RADIUS_REARTH)?;
    }
    let flux = parse_flux(&mut t)?;
    let spin = parse_spin(&mut t, radius.is_some(), constants)?;
    t.finish(BODY_KEYS)?;
    Ok(BodySpec {
        name,
        mass_msun,
        elements: Elements {
            a_au: a,
            e,
            inc: inc.to_radians(),
            longa: longa.to_radians(),
            varpi: varpi.to_radians(),
            mean_anomaly: ma.to_radians(),
        },
        state: None,
        secular_a_au: None,
        gr,
        radius_rearth: radius,
        flux_w_m2: flux,
        spin,
    })
}

/// `flux_w_m2`: the stellar flux at the body's semi-major axis, W/m^2 (insolation).
pub(crate) fn parse_flux(t: &mut Table) -> Result<Option<f64>> {
    match t.opt_f64("flux_w_m2")? {
        Some(f) => Ok(Some(t.check("flux_w_m2", f, &limits::FLUX_W_M2)?)),
        None => Ok(None),
    }
}
