//! Laplace-Lagrange (LL2) against published tables and its own invariants.

mod common;
use common::*;

use milank::orbit::ll2::LaplaceLagrange;
use milank::orbit::OrbitHistory;

/// Deitrick et al. (2018) Table 3, secular solution, mass set A: (g_i, s_i) arcsec/yr.
const TABLE3_A: [(f64, f64); 5] = [
    (4923.54, -4932.41),
    (659.46, -681.49),
    (76.54, -1.56e-5),
    (53.24, -21.71),
    (16.92, -63.27),
];
/// Same, mass set B.
const TABLE3_B: [(f64, f64); 5] = [
    (2960.31, -2966.71),
    (409.23, -423.26),
    (61.05, 2.35e-6),
    (38.16, -14.07),
    (11.02, -45.17),
];

/// The paper numbers modes in the order of the reference code's eigen-solver; milank numbers
/// mode i after the body that dominates its eigenvector (e.g. the 4923"/yr mode lives mostly on
/// the light planet c, squeezed between b and d). So each published value is matched to the
/// nearest computed frequency, and each computed frequency may be used once.
fn check_table(case_name: &str, table: &[(f64, f64); 5], tol: f64) {
    let ll = LaplaceLagrange::from_system(&system(case_name)).unwrap();
    let g = ll.g_arcsec_yr();
    let s = ll.s_arcsec_yr();
    let mut used_g = [false; 5];
    let mut used_s = [false; 5];
    for &(gp, sp) in table {
        let (ig, gv) = nearest(&g, gp);
        assert!(!used_g[ig]);
        used_g[ig] = true;
        assert!(
            rel(gv, gp) < tol,
            "{case_name}: g {gv} vs Table 3 {gp}: {:.2e}",
            rel(gv, gp)
        );
        let (is, sv) = nearest(&s, sp);
        assert!(!used_s[is]);
        used_s[is] = true;
        if sp.abs() > 1.0 {
            assert!(
                rel(sv, sp) < tol,
                "{case_name}: s {sv} vs Table 3 {sp}: {:.2e}",
                rel(sv, sp)
            );
        } else {
            // The invariable-plane mode: zero up to rounding (the paper prints 1e-5 noise).
            assert!(sv.abs() < 1e-4, "{sv}");
        }
    }
}

#[test]
fn kepler62_set_a_matches_table3_within_0p05_percent() {
    check_table("kepler62_A.toml", &TABLE3_A, 5e-4);
}

#[test]
fn kepler62_set_b_matches_table3_within_0p3_percent() {
    check_table("kepler62_B.toml", &TABLE3_B, 3e-3);
}

/// The fastest secular rate (it sets the N-body averaging block and the stored orbit's node
/// spacing) is Kepler-62 A's |s1| of the seed paper's Table 3, 4932.41"/yr, within the
/// table's 0.05% (a mutant returning 0 or one kind only was not caught before).
#[test]
fn fastest_rate_is_table3s_largest_frequency() {
    let sys = system("kepler62_A.toml");
    let ll = LaplaceLagrange::from_system(&sys).unwrap();
    let fastest = ll.fastest_rate_rad_yr() * milank::constants::ARCSEC_PER_RAD;
    assert!(rel(fastest, 4932.41) < 5e-4, "fastest {fastest}\"/yr");
}

#[test]
fn table3_needs_gr_on_b_alone() {
    // With GR on every planet g3 moves by about +5% (the independent check quoted in the
    // issue): Table 3 is not reproduced, which is why the shipped case sets gr on b only.
    // GR adds to the diagonal of A only, the apsidal rate 3 (G M)^(3/2) / (c^2 a^(5/2)
    // (1 - e^2)) of each planet (seed paper Eqs. 9-10), all >= 0; A is symmetric in the
    // weighted basis, so by Weyl's inequality every g moves up, by at most the largest of
    // the added rates (c's, 7.9"/yr): a GR term of the wrong sign or size fails.
    let base = system("kepler62_A.toml");
    let g0 = LaplaceLagrange::from_system(&base).unwrap().g_arcsec_yr();
    let mut sys = base.clone();
    let mut added_max: f64 = 0.0;
    for b in &mut sys.bodies {
        if !b.gr {
            let gm = milank::constants::G_AU3_MSUN_YR2 * sys.star_mass_msun;
            let (a, e) = (b.elements.a_au, b.elements.e);
            let c = milank::constants::C_AU_YR;
            let rate = 3.0 * gm.powf(1.5) / (c * c * a.powf(2.5) * (1.0 - e * e));
            added_max = added_max.max(rate * milank::constants::ARCSEC_PER_RAD);
        }
        b.gr = true;
    }
    let g = LaplaceLagrange::from_system(&sys).unwrap().g_arcsec_yr();
    let (_, g3) = nearest(&g, 76.54);
    assert!(rel(g3, 76.54) > 0.03, "g3 with GR everywhere: {g3}");
    let mut up0 = g0.clone();
    let mut up = g.clone();
    up0.sort_by(f64::total_cmp);
    up.sort_by(f64::total_cmp);
    for (a, b) in up0.iter().zip(&up) {
        let d = b - a;
        assert!(
            d > 0.0 && d <= added_max * (1.0 + 1e-6),
            "g {a} -> {b}: shift {d} outside (0, {added_max}]"
        );
    }
}

#[test]
fn kepler62_f_inclination_amplitudes_table5() {
    // Deitrick et al. (2018) Table 5, set A: I4 = 0.1729 deg (mode s4 = -21.71"/yr),
    // I5 = 0.08692 deg (s5 = -63.27"/yr), within 0.1%.
    let sys = system("kepler62_A.toml");
    let ll = LaplaceLagrange::from_system(&sys).unwrap();
    let f = sys.index_of("f").unwrap();
    let s = ll.s_arcsec_yr();
    let (m4, _) = nearest(&s, -21.71);
    let (m5, _) = nearest(&s, -63.27);
    let i4 = ll.inc_amplitude_rad(f, m4).to_degrees();
    let i5 = ll.inc_amplitude_rad(f, m5).to_degrees();
    assert!(rel(i4, 0.1729) < 1e-3, "I4 = {i4}");
    assert!(rel(i5, 0.08692) < 1e-3, "I5 = {i5}");
}

#[test]
fn solar_system_matches_brouwer_van_woerkom() {
    // Brouwer & van Woerkom (1950), as tabulated by Murray & Dermott (1999, Table 7.1):
    // pure Laplace-Lagrange with mean semi-major axes (JPL approximate mean elements at
    // J2000, set in solar_system.toml), no GR (BvW's g1 = 5.46 lacks Mercury's 0.43"/yr).
    // Their g5, g6 and s6 include a correction for the Jupiter-Saturn great inequality
    // (near 5:2 resonance) that plain LL lacks, so those three are not compared.
    let bvw_g = [
        5.46326, 7.34474, 17.32832, 18.00233, 4.29591, 27.77406, 2.71931, 0.63332,
    ];
    let bvw_s = [
        -5.20154, -6.57080, -18.74359, -17.63331, 0.0, -25.73355, -2.90266, -0.67752,
    ];
    let mut sys = system("solar_system.toml");
    for b in &mut sys.bodies {
        b.gr = false;
    }
    let ll = LaplaceLagrange::from_system(&sys).unwrap();
    let g = ll.g_arcsec_yr();
    let s = ll.s_arcsec_yr();
    // g7 is held to 0.5%: plain LL gives 2.7075 with DE421 masses and 2.7081 with the masses
    // BvW adopted (which bring g1-g4, s1-s4 to 1e-4 of their table), 0.4% below their 2.7193:
    // their Uranus frequency also carries part of the Jupiter-Saturn second-order correction.
    for i in [0usize, 1, 2, 3, 6, 7] {
        let (_, gv) = nearest(&g, bvw_g[i]);
        let tol = if i == 6 { 5e-3 } else { 3e-3 };
        assert!(rel(gv, bvw_g[i]) < tol, "g{}: {gv} vs {}", i + 1, bvw_g[i]);
        let (_, sv) = nearest(&s, bvw_s[i]);
        assert!(rel(sv, bvw_s[i]) < 3e-3, "s{}: {sv} vs {}", i + 1, bvw_s[i]);
    }
    // Mode numbering: every solar-system mode is dominated by its own planet.
    for i in [0usize, 1, 6, 7] {
        assert!(
            rel(g[i], bvw_g[i]) < 5e-3,
            "mode {} is not planet {}'s",
            i + 1,
            i + 1
        );
    }
}

#[test]
fn ll2_conserves_the_quadratic_amd_exactly() {
    // The LL2 equations are Hamiltonian with A and B symmetric under the weights
    // m_j n_j a_j^2, so sum w (h^2+k^2)/2 + 2 w (p^2+q^2) is an exact invariant of the closed
    // form (to rounding), however long the run.
    for name in ["kepler62_A.toml", "tsys.toml", "solar_system.toml"] {
        let ll = LaplaceLagrange::from_system(&system(name)).unwrap();
        let c0 = ll.quadratic_amd(0.0);
        for t in [1e3, 1.234e5, 1e6, -3.3e6, 1e7] {
            let c = ll.quadratic_amd(t);
            assert!(rel(c, c0) < 1e-11, "{name} t={t}: {:.2e}", rel(c, c0));
        }
    }
}

#[test]
fn ll2_solution_satisfies_its_equations() {
    // d/dt (h, k) = (A k, -A h) and d/dt (p, q) = (B q, -B p) at arbitrary times, and the
    // closed form starts from the case's initial conditions.
    let sys = system("tsys.toml");
    let mut ll = LaplaceLagrange::from_system(&sys).unwrap();
    let n = ll.len();
    for (j, b) in sys.bodies.iter().enumerate() {
        let x0 = ll.hkpq(j, 0.0);
        let e0 = b.elements.hkpq();
        for c in 0..4 {
            assert!((x0[c] - e0[c]).abs() < 1e-13, "initial state of {}", b.name);
        }
    }
    for &t in &[0.0, 5.0e4, 7.7e5] {
        let x: Vec<[f64; 4]> = (0..n).map(|j| ll.hkpq(j, t)).collect();
        for j in 0..n {
            let d = ll.hkpq_dot(j, t);
            let mut dh = 0.0;
            let mut dk = 0.0;
            let mut dp = 0.0;
            let mut dq = 0.0;
            for k in 0..n {
                dh += ll.a_matrix[(j, k)] * x[k][1];
                dk -= ll.a_matrix[(j, k)] * x[k][0];
                dp += ll.b_matrix[(j, k)] * x[k][3];
                dq -= ll.b_matrix[(j, k)] * x[k][2];
            }
            let scale = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in d.iter().zip([dh, dk, dp, dq]) {
                assert!((a - b).abs() < 1e-9 * scale, "{a} vs {b}");
            }
            let smp = ll.sample(j, t).unwrap();
            assert_eq!(smp.dpdt_per_yr, d[2]);
        }
    }
}

#[test]
fn gr_term_on_the_diagonal() {
    // delta_R = 3 n^3 a^2 / (c^2 (1 - e^2)) (seed paper Eq. 11): for Mercury 0.430"/yr
    // (Einstein's 43"/century).
    let mut sys = system("solar_system.toml");
    let ll_gr = LaplaceLagrange::from_system(&sys).unwrap();
    for b in &mut sys.bodies {
        b.gr = false;
    }
    let ll = LaplaceLagrange::from_system(&sys).unwrap();
    let d = (ll_gr.a_matrix[(0, 0)] - ll.a_matrix[(0, 0)]) * milank::constants::ARCSEC_PER_RAD;
    assert!((d - 0.4298).abs() < 0.002, "Mercury GR: {d} arcsec/yr");
}

/// The symmetric form used above `SYMMETRIC_SOLVER_ABOVE` bodies and the general solver give
/// the same eigenvalues and mode shapes (a second method: Murray & Dermott's matrices are
/// similar to symmetric ones), on the solar system (8 bodies, GR on) and on a chain of 12
/// planets; and a 300-body system is solved (it took 27 s by the general path alone).
#[test]
fn symmetric_and_general_eigen_solvers_agree() {
    use milank::orbit::ll2::{eigen_decompose, eigen_decompose_symmetric, ll_matrices, LlInput};
    let check = |inp: &LlInput| {
        let (a, b) = ll_matrices(inp);
        let n = inp.a_au.len();
        let d: Vec<f64> = (0..n)
            .map(|j| {
                let m = inp.masses_msun[j];
                let nj = milank::orbit::ll2::mean_motion_rad_yr(inp.star_mass_msun, m, inp.a_au[j]);
                m * (inp.star_mass_msun + m) / (nj * inp.a_au[j])
            })
            .collect();
        for m in [&a, &b] {
            let (v1, e1) = eigen_decompose(m, "test").unwrap();
            let (v2, e2) = eigen_decompose_symmetric(m, &d).unwrap();
            let scale = v1.iter().fold(0.0f64, |x, v| x.max(v.abs()));
            for (i, l) in v1.iter().enumerate() {
                // The same eigenvalue in the other list, and the same vector up to sign.
                let (k, l2) = v2
                    .iter()
                    .enumerate()
                    .min_by(|x, y| (x.1 - l).abs().total_cmp(&(y.1 - l).abs()))
                    .unwrap();
                assert!((l2 - l).abs() <= 1e-10 * scale, "eigenvalue {l} vs {l2}");
                if l.abs() < 1e-9 * scale {
                    continue; // the zero mode of B: both unit vectors of one null space
                }
                let dot: f64 = (0..n).map(|j| e1[(j, i)] * e2[(j, k)]).sum();
                assert!(
                    (dot.abs() - 1.0).abs() < 1e-8,
                    "mode {i}: |v1 . v2| = {dot}"
                );
            }
        }
    };
    check(&milank::orbit::ll2::LlInput::from_system(&system(
        "solar_system.toml",
    )));
    let chain = |n: usize| LlInput {
        star_mass_msun: 1.0,
        masses_msun: (0..n).map(|i| 1e-5 * (1.0 + (i % 3) as f64)).collect(),
        a_au: (0..n).map(|i| 0.5 * 1.3f64.powi(i as i32)).collect(),
        hkpq: (0..n)
            .map(|i| [0.01, 0.02 * (i as f64).cos(), 0.003, 0.002])
            .collect(),
        gr: vec![false; n],
    };
    check(&chain(12));
    let big = milank::orbit::ll2::LaplaceLagrange::new(chain(300)).unwrap();
    assert_eq!(big.g_arcsec_yr().len(), 300);
    assert!(big.g_arcsec_yr().iter().all(|g| g.is_finite() && *g > 0.0));
}

#[test]
fn ecc_amplitudes_bound_the_two_mode_eccentricity() {
    // With two planets, k + i h of body j is A_j1 e^{i(g1 t + b1)} + A_j2 e^{i(g2 t + b2)}
    // (seed paper Sect. 2.1): over one beat period 2 pi / |g1 - g2| its modulus runs from
    // |A_j1 - A_j2| to A_j1 + A_j2 exactly. Sampled 20000 times a beat the extremes are
    // within 1e-6 of those (sampling error ~(2 pi / 20000)^2 / 8 relative).
    let text = "name = \"Jupiter and Saturn\"\n[star]\nmass_msun = 1.0\n\
                [[body]]\nname = \"J\"\nmass_mjup = 1.0\na_au = 5.2\ne = 0.048\ninc_deg = 1.3\n\
                longa_deg = 100.5\nvarpi_deg = 14.8\n\
                [[body]]\nname = \"S\"\nmass_mjup = 0.299\na_au = 9.55\ne = 0.054\ninc_deg = 2.5\n\
                longa_deg = 113.7\nvarpi_deg = 92.4\n\
                [run]\nyears = 1e6\noutput_years = 1e3\nmodel = \"ll2\"\n";
    let case =
        milank::case::Case::from_str(text, std::path::Path::new("js.toml"), &Default::default())
            .unwrap();
    let ll = LaplaceLagrange::from_system(&case.prepare().unwrap()).unwrap();
    assert_eq!(ll.len(), 2);
    let g = ll.g_arcsec_yr();
    let beat_yr = 1_296_000.0 / (g[0] - g[1]).abs();
    for j in 0..2 {
        let (a1, a2) = (ll.ecc_amplitude(j, 0), ll.ecc_amplitude(j, 1));
        assert!(a1 > 0.0 && a2 > 0.0, "body {j}: {a1} {a2}");
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for n in 0..=20_000 {
            let [h, k, _, _] = ll.hkpq(j, beat_yr * n as f64 / 20_000.0);
            let e = h.hypot(k);
            lo = lo.min(e);
            hi = hi.max(e);
        }
        assert!(
            rel(hi, a1 + a2) < 1e-6,
            "body {j}: max e {hi} vs {}",
            a1 + a2
        );
        assert!(
            (lo - (a1 - a2).abs()).abs() < 1e-6 * (a1 + a2),
            "body {j}: min e {lo}"
        );
    }
}
