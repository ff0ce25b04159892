//! DISTROT: the obliquity (spin-axis) solver of a rigid planet driven by any orbit history.
//!
//! # Method
//!
//! Equation numbers are those of the seed paper (Deitrick et al. 2018, AJ 155, 60) as
//! numbered in its text; each is also named by its quantity.
//!
//! The spin axis of a rigid, oblate planet precesses under the stellar torque on its
//! equatorial bulge, averaged over the orbit (secular), while the orbit plane itself moves
//! (given by an [`OrbitHistory`](crate::orbit::OrbitHistory): p, q and their derivatives).
//! The equations are those of Kinoshita (1977) as used by Laskar (1986, 1993) and by the seed
//! paper (Deitrick et al. 2018, AJ 155, 60, Section 2.2), in the obliquity `eps` and the
//! precession angle `psi` (seed paper Eqs. 12-13):
//!
//! ```text
//! dpsi/dt = R(eps) - cot(eps) [A sin(psi) + B cos(psi)] - 2 Gamma - p_g
//! deps/dt = -B sin(psi) + A cos(psi)
//! R(eps)  = 3 k^2 M* / (a^3 nu) * (J2 / (C/MR^2)) * S0 * cos(eps)      (Eq. 14)
//! S0      = (1 - e^2)^(-3/2) / 2                                        (Eq. 15)
//! A       = 2 / sqrt(1 - p^2 - q^2) * [dq/dt + p Gamma]                 (Eq. 16)
//! B       = 2 / sqrt(1 - p^2 - q^2) * [dp/dt - q Gamma]                 (Eq. 17)
//! Gamma   = q dp/dt - p dq/dt                                           (Eq. 18)
//! ```
//!
//! (A carries the sign correction to Armstrong et al. 2014, Eq. 8, noted in the seed paper.)
//! They are integrated in the rectangular variables `xi = sin eps sin psi`,
//! `zeta = sin eps cos psi`, `chi = cos eps` (seed paper Eqs. 19-24; Laskar 1993), which have
//! no singularity at `eps = 0` and keep the sign of `cos eps` beyond 90 deg. Writing
//! `W = R(eps) - 2 Gamma - p_g`, the chain rule applied to Eqs. 12-13 gives exactly
//!
//! ```text
//! dxi/dt   = -B chi + zeta W
//! dzeta/dt =  A chi - xi W
//! dchi/dt  =  B xi - A zeta
//! ```
//!
//! with `R(eps) = alpha chi`. The seed paper writes `sqrt(1 - xi^2 - zeta^2)` where this
//! module writes `chi`: they are equal for `eps <= 90 deg`, and only `chi` is right beyond.
//! The right-hand side is a rotation, `d(xi, zeta, chi)/dt = w x (xi, zeta, chi)` with
//! `w = (A, B, W)`, so `xi^2 + zeta^2 + chi^2 = 1` is conserved by the flow; the solver never
//! re-normalises, and the drift of this norm measures the integration error.
//!
//! `p_g = delta_R / 2` is the relativistic (geodetic) precession of the spin (Barker &
//! O'Connell 1970), `delta_R = 3 n^3 a^2 / (c^2 (1 - e^2))` (seed paper Eq. 11), included when
//! [`SpinParams::gr`] is set. `J2` follows the hydrostatic scaling of Brasser et al. (2014),
//! seed paper Eq. 25, `J2 = J2_E (nu/nu_E)^2 (R/R_E)^3 (M/M_E)^-1`, floored at Venus's J2
//! (Yoder 1995), unless an explicit `j2` is given.
//!
//! A forced precession rate ([`crate::system::SpinPhysics::forced_precession_arcsec_yr`]) replaces `R(eps)` by
//! a constant, whatever the orbit model (the seed paper's way of mimicking the Moon for Earth:
//! 50.290966 arcsec/yr, Laskar 1993). The reference code ignores the forced rate under its
//! Laplace-Lagrange orbit model; this module applies it always.
//!
//! Both solvers, [`integrate_spin`] for one axis and [`integrate_spin_lanes`] for many axes of
//! one body in lockstep, run one adaptive step loop with error control and dense output
//! ([`crate::integrate::Integrator`]; the orbit history sampled inside the right-hand side);
//! they differ only in the equations they advance and in what they record.
//!
//! # Validity
//!
//! Rigid body in principal-axis rotation about its figure axis (no wobble, no nutation at the
//! orbital or rotation period: the torque is averaged over the orbit); no satellite torque
//! (except through a forced precession rate); no core-mantle dissipation, and tidal dissipation only
//! in [`integrate_spin_tidal`] (the star's equilibrium tide on the planet); secular
//! (orbit-averaged) orbital forcing; any obliquity 0-180 deg. The orbit inclination to the
//! reference plane must stay below 180 deg (`p^2 + q^2 < 1`).
//!
//! # Sources
//!
//! Kinoshita (1977, Celest. Mech. 15, 277); Laskar (1986, A&A 157, 59); Laskar, Joutel &
//! Boudin (1993, A&A 270, 522); Armstrong et al. (2014, Astrobiology 14, 277), sign of A
//! corrected in the seed paper; Barker & O'Connell (1970, Phys. Rev. D 2, 1428) for `p_g`;
//! Brasser et al. (2014, MNRAS 444, 3721) for the J2 scaling; Yoder (1995) for Venus's J2.

mod driver;
mod equations;
mod lanes;
mod solver;
mod tidal;
#[cfg(test)]
mod tidal_tests;

pub use equations::{
    orbit_rotation_terms, spin_derivatives, SpinParams, SpinState, MAX_ALPHA_OVER_SPIN,
};
pub use lanes::{integrate_spin_lanes, spin_lanes_obliquity_range, LaneRun, SpinLane, LANE_METHOD};
pub use solver::{integrate_spin, SpinSample, SPIN_METHOD};
pub use tidal::{integrate_spin_tidal, JumpHold, SpinTide, TidalSpinRun, TidalStart, CPL_JUMPS};
