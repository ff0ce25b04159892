//! Insolation (src/analysis/insolation.rs) against closed forms and against an independent
//! brute-force oracle written here (hour-angle and time quadrature with its own Kepler
//! solver; it never calls the library):
//! - the global annual mean is S / (4 sqrt(1 - e^2)) and the annual mean at a pole is
//!   S sin(eps) / (pi sqrt(1 - e^2)) (Berger 1978; Ward 1974);
//! - at an equinox the equator receives S / pi (a/r)^2;
//! - polar night is exactly zero;
//! - daily means, annual and caloric means, and the peak agree with the oracle.

use std::f64::consts::{PI, TAU};

use milank::analysis::insolation::{
    annual_mean_w_m2, caloric_half_year_w_m2, daily_mean_w_m2, peak_daily_w_m2, solar_longitude_at,
    summer_energy_gj_m2, Geometry, Season,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const S: f64 = 1361.0;

fn earth() -> Geometry {
    // J2000 (La2004): e = 0.016702, eps = 23.439 deg, varpi = 102.92 deg from the equinox.
    Geometry {
        e: 0.016_702_362_254_922_88,
        obliquity_rad: 0.409_092_804_222_341_5,
        varpi_rad: 1.796_256_991_128_036,
    }
}

/// Oracle: the daily mean of S (a/r)^2 max(0, cos zenith) over the hour angle, by the
/// midpoint rule on 20000 hour angles.
fn oracle_daily(g: &Geometry, lat: f64, lambda: f64) -> f64 {
    oracle_daily_n(g, lat, lambda, 20_000)
}

fn oracle_daily_n(g: &Geometry, lat: f64, lambda: f64, n: usize) -> f64 {
    let sd = g.obliquity_rad.sin() * lambda.sin();
    let cd = (1.0 - sd * sd).sqrt();
    let ar = (1.0 - g.e * (lambda - g.varpi_rad).cos()) / (1.0 - g.e * g.e);
    let mut sum = 0.0;
    for i in 0..n {
        let h = -PI + TAU * (i as f64 + 0.5) / n as f64;
        sum += (lat.sin() * sd + lat.cos() * cd * h.cos()).max(0.0);
    }
    S * ar * ar * sum / n as f64
}

/// Oracle: solar longitude at a fraction f of the year after the vernal equinox, by
/// bisection on the mean anomaly (its own Kepler solver).
fn oracle_longitude(g: &Geometry, f: f64) -> f64 {
    let e = g.e;
    let mean_of_true = |nu: f64| {
        let ea = 2.0 * (((1.0 - e) / (1.0 + e)).sqrt() * (nu / 2.0).tan()).atan();
        ea - e * ea.sin()
    };
    // True anomaly of the equinox (lambda = 0).
    let nu0 = (-g.varpi_rad - PI).rem_euclid(TAU);
    let nu0s = if nu0 > PI { nu0 - TAU } else { nu0 };
    let m0 = mean_of_true(nu0s);
    let m = m0 + TAU * f;
    // Solve M(nu) = m by bisection on nu in [m - 1, m + 1] (e small), unwrapped.
    let unwrap = |nu: f64| {
        let k = ((nu - PI) / TAU).ceil();
        mean_of_true(nu - k * TAU) + k * TAU
    };
    let (mut a, mut b) = (m - 1.0, m + 1.0);
    for _ in 0..200 {
        let c = 0.5 * (a + b);
        if unwrap(c) < m {
            a = c;
        } else {
            b = c;
        }
    }
    0.5 * (a + b) + g.varpi_rad + PI
}

/// Oracle: the time mean of the daily insolation over fractions [f0, f1] of the year.
fn oracle_time_mean(g: &Geometry, lat: f64, f0: f64, f1: f64, n: usize) -> f64 {
    let mut sum = 0.0;
    for i in 0..n {
        let f = f0 + (f1 - f0) * (i as f64 + 0.5) / n as f64;
        sum += oracle_daily_n(g, lat, oracle_longitude(g, f), 4000);
    }
    sum / n as f64
}

#[test]
fn daily_insolation_matches_the_hour_angle_oracle() {
    let mut rng = ChaCha8Rng::seed_from_u64(1978);
    for _ in 0..300 {
        let g = Geometry {
            e: rng.gen_range(0.0..0.3),
            obliquity_rad: rng.gen_range(0.0..1.5),
            varpi_rad: rng.gen_range(0.0..TAU),
        };
        let lat = rng.gen_range(-FRAC_PI_2_..FRAC_PI_2_);
        let l = rng.gen_range(0.0..TAU);
        let got = daily_mean_w_m2(S, &g, lat, l);
        let want = oracle_daily(&g, lat, l);
        // Midpoint rule on a function with a kink at sunrise: error ~ (2 pi / n)^2 S.
        assert!(
            (got - want).abs() < 1e-5 * S,
            "{g:?} {lat} {l}: {got} vs {want}"
        );
        assert!(got >= 0.0);
    }
}

const FRAC_PI_2_: f64 = std::f64::consts::FRAC_PI_2;

#[test]
fn closed_forms() {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    for _ in 0..20 {
        let g = Geometry {
            e: rng.gen_range(0.0..0.4),
            obliquity_rad: rng.gen_range(0.05..1.5),
            varpi_rad: rng.gen_range(0.0..TAU),
        };
        let root = (1.0 - g.e * g.e).sqrt();
        // Pole: S sin(eps) / (pi sqrt(1 - e^2)), both poles.
        let pole = S * g.obliquity_rad.sin() / (PI * root);
        for lat in [FRAC_PI_2_, -FRAC_PI_2_] {
            let a = annual_mean_w_m2(S, &g, lat);
            assert!((a / pole - 1.0).abs() < 1e-10, "pole {a} vs {pole}");
        }
        // Global mean: the cos(latitude)-weighted mean of the annual means, by
        // Gauss-Legendre-like dense midpoint quadrature in sin(latitude).
        let n = 2000;
        let mut glob = 0.0;
        for i in 0..n {
            let mu = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            glob += annual_mean_w_m2(S, &g, mu.asin()) / n as f64;
        }
        let want = S / (4.0 * root);
        assert!((glob / want - 1.0).abs() < 2e-6, "global {glob} vs {want}");
    }
    // Equator at the vernal equinox: S / pi (a/r)^2.
    let g = earth();
    let ar = (1.0 - g.e * (0.0 - g.varpi_rad).cos()) / (1.0 - g.e * g.e);
    let q = daily_mean_w_m2(S, &g, 0.0, 0.0);
    assert!((q / (S / PI * ar * ar) - 1.0).abs() < 1e-14);
    // Polar night: exactly zero, e.g. the north pole from the autumn to the spring equinox.
    for l in [3.2, 4.0, 4.712, 6.2] {
        assert_eq!(daily_mean_w_m2(S, &g, FRAC_PI_2_, l), 0.0);
    }
    // At 80 N: night while the star is more than 10 deg south (lambda in (3.59, 5.83)).
    for l in [3.7, 4.712, 5.7] {
        assert_eq!(daily_mean_w_m2(S, &g, 80f64.to_radians(), l), 0.0);
    }
}

#[test]
fn time_averages_and_peak_match_the_oracle() {
    for g in [
        earth(),
        Geometry {
            e: 0.2,
            obliquity_rad: 0.9,
            varpi_rad: 4.0,
        },
    ] {
        for lat_deg in [-80.0, -45.0, 0.0, 30.0, 65.0, 89.0] {
            let lat = f64::to_radians(lat_deg);
            let n = 1000;
            let a = annual_mean_w_m2(S, &g, lat);
            let want = oracle_time_mean(&g, lat, 0.0, 1.0, n);
            assert!(
                (a - want).abs() < 2e-4 * S,
                "annual {lat_deg}: {a} vs {want}"
            );
            // Caloric summer: the half year centred on the local summer solstice.
            let sol = if lat >= 0.0 { 0.5 * PI } else { 1.5 * PI };
            // The solstice's fraction of the year, by bisection (the longitude grows with f
            // from 0 at the equinox to 2 pi a year later).
            let (mut fa, mut fb) = (0.0, 1.0);
            for _ in 0..60 {
                let fm = 0.5 * (fa + fb);
                if (oracle_longitude(&g, fm) - oracle_longitude(&g, 0.0)) < sol {
                    fa = fm;
                } else {
                    fb = fm;
                }
            }
            let f_sol = 0.5 * (fa + fb);
            let c = caloric_half_year_w_m2(S, &g, lat, Season::Summer);
            let want = oracle_time_mean(&g, lat, f_sol - 0.25, f_sol + 0.25, n);
            assert!(
                (c - want).abs() < 2e-4 * S,
                "caloric {lat_deg}: {c} vs {want}"
            );
            // Peak: no daily value of the oracle's year exceeds it, and one comes close.
            let (p, _) = peak_daily_w_m2(S, &g, lat);
            let best = (0..3600)
                .map(|i| oracle_daily_n(&g, lat, TAU * i as f64 / 3600.0, 4000))
                .fold(0.0, f64::max);
            assert!(
                p >= best - 1e-4 * S && p - best < 2e-3 * S,
                "peak {lat_deg}: {p} vs {best}"
            );
        }
    }
}

#[test]
fn solar_longitude_follows_keplers_second_law() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let g = Geometry {
            e: rng.gen_range(0.0..0.5),
            obliquity_rad: 0.4,
            varpi_rad: rng.gen_range(0.0..TAU),
        };
        let f = rng.gen_range(0.0..1.0);
        let got = solar_longitude_at(&g, f).rem_euclid(TAU);
        let want = oracle_longitude(&g, f).rem_euclid(TAU);
        let d = (got - want).abs().min(TAU - (got - want).abs());
        assert!(d < 1e-9, "{g:?} f {f}: {got} vs {want}");
    }
    // The equinox is at f = 0.
    let g = earth();
    assert!(
        solar_longitude_at(&g, 0.0)
            .rem_euclid(TAU)
            .min(TAU - solar_longitude_at(&g, 0.0).rem_euclid(TAU))
            < 1e-12
    );
}

#[test]
fn summer_energy_counts_days_above_the_threshold() {
    // Threshold 0: the whole year's energy = annual mean x year; above the peak: nothing.
    let g = earth();
    let lat = 65f64.to_radians();
    let year = 365.25 * 86400.0;
    let all = summer_energy_gj_m2(S, &g, lat, 0.0, year);
    let want = annual_mean_w_m2(S, &g, lat) * year * 1e-9;
    assert!((all / want - 1.0).abs() < 1e-4, "{all} vs {want}");
    let (peak, _) = peak_daily_w_m2(S, &g, lat);
    assert_eq!(summer_energy_gj_m2(S, &g, lat, peak + 1.0, year), 0.0);
    // Huybers (2006) 275 W/m^2 at 65 N today: a few GJ/m^2.
    let j = summer_energy_gj_m2(S, &g, lat, 275.0, year);
    assert!((3.0..8.0).contains(&j), "{j}");
}

/// Against the independent `inso` package (data/peers/inso_reference.json, made by
/// validation/peers/insolation_inso.py): Earth's J2000 orbit at 20 latitudes x 24 solar
/// longitudes, and 65 N at the June solstice every kyr over the past and next 1 Myr from
/// La2004's elements, within 1e-6 relative (both evaluate Berger's closed form; the
/// difference is rounding); inso's caloric summer at 65 N within 1e-6 too (it integrates with
/// elliptic integrals, milank by Gauss-Legendre quadrature).
#[test]
fn matches_the_inso_package() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/peers/inso_reference.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let s0 = v["solar_constant_w_m2"].as_f64().unwrap();
    let j = &v["earth_j2000"];
    let g = Geometry {
        e: j["e"].as_f64().unwrap(),
        obliquity_rad: j["obliquity_rad"].as_f64().unwrap(),
        varpi_rad: j["varpi_rad"].as_f64().unwrap(),
    };
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1.0);
    let daily = v["earth_daily"].as_array().unwrap();
    assert_eq!(daily.len(), 480);
    let mut worst: f64 = 0.0;
    for d in daily {
        let lat = d["lat_deg"].as_f64().unwrap().to_radians();
        let lon = d["lon_deg"].as_f64().unwrap().to_radians();
        let want = d["q_w_m2"].as_f64().unwrap();
        let got = daily_mean_w_m2(s0, &g, lat, lon);
        worst = worst.max(rel(got, want));
    }
    assert!(worst < 1e-6, "daily: worst relative difference {worst:.2e}");
    let la = |file: &str| -> Vec<(f64, Geometry)> {
        let text =
            std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file))
                .unwrap();
        text.lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with("t_kyr"))
            .map(|l| {
                let x: Vec<f64> = l.split(',').map(|c| c.trim().parse().unwrap()).collect();
                (
                    x[0],
                    Geometry {
                        e: x[1],
                        obliquity_rad: x[2],
                        varpi_rad: x[3],
                    },
                )
            })
            .collect()
    };
    for (key, file) in [
        ("june_65n_past", "data/la2004_earth_past_1myr.csv"),
        ("june_65n_future", "data/la2004_earth_future_1myr.csv"),
    ] {
        let rows = la(file);
        let refs = v[key].as_array().unwrap();
        assert_eq!(rows.len(), refs.len());
        let mut worst: f64 = 0.0;
        for ((t, g), r) in rows.iter().zip(refs) {
            assert_eq!(*t, r["t_kyr"].as_f64().unwrap());
            let got = daily_mean_w_m2(s0, g, 65f64.to_radians(), std::f64::consts::FRAC_PI_2);
            worst = worst.max(rel(got, r["q_w_m2"].as_f64().unwrap()));
        }
        assert!(worst < 1e-6, "{key}: worst relative difference {worst:.2e}");
    }
    let rows = la("data/la2004_earth_past_1myr.csv");
    let mut worst: f64 = 0.0;
    for ((_, g), r) in rows
        .iter()
        .zip(v["caloric_summer_65n_past"].as_array().unwrap())
    {
        let got = caloric_half_year_w_m2(s0, g, 65f64.to_radians(), Season::Summer);
        worst = worst.max(rel(got, r["q_w_m2"].as_f64().unwrap()));
    }
    assert!(
        worst < 1e-6,
        "caloric summer: worst relative difference {worst:.2e}"
    );
}

/// The seed paper's Fig. 19 (Sect. 5.3): peak insolation of Kepler-62 f at every latitude,
/// stellar constant 573.18 W/m^2, for point b (Prot 1.091 d, eps0 7.5 deg) and for Prot
/// 0.6 d, eps0 52.5 deg, over 1 Myr (RD4). The paper states that at point b "the annual
/// insolation changes dramatically ..., especially for the poles, as the obliquity
/// oscillates", and that in the high-obliquity case "the poles receive more intense seasonal
/// insolation than the equator" and "undergo variations in peak stellar flux of ~40 W/m^2".
/// Measured here: point b's poles vary by 205 (N) and 170 (S) W/m^2; at 0.6 d both poles
/// peak above the equator at every time, and vary by ~320-360 W/m^2 over the Myr, most of it
/// from e (0.075-0.159) and the perihelion's longitude against the solstice (the (a/r)^2 of
/// the solstice moves between (1 - e)^-2 and (1 + e)^-2); the obliquity's own part (52.5 to
/// 62.1 deg at fixed orbit) is 63 W/m^2, the order of the paper's ~40.
#[test]
fn kepler62f_fig19_peak_insolation() {
    use milank::analysis::insolation::{field, Quantity};
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/cases/kepler62_A.toml"),
    )
    .unwrap();
    assert!(base.contains("flux_w_m2 = 573.18"));
    let run = |obl: &str, prot: &str| {
        let text = base
            .replace("obliquity_deg = 15.0", &format!("obliquity_deg = {obl}"))
            .replace(
                "rot_period_days = 1.091",
                &format!("rot_period_days = {prot}"),
            );
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("validation/cases/kepler62_A.toml");
        let overrides = milank::case::RunOverrides {
            output_years: Some(1000.0),
            ..Default::default()
        };
        let case = milank::case::Case::from_str(&text, &path, &overrides).unwrap();
        let sys = case.prepare().unwrap();
        let res = case.run_prepared(&sys).unwrap();
        let j = sys.index_of("f").unwrap();
        let f = res.body("f").unwrap().clone();
        let s: Vec<f64> = f
            .orbit
            .iter()
            .map(|o| sys.flux_at_w_m2(j, o.a_au).unwrap())
            .collect();
        let g = Geometry::of_series(&f).unwrap();
        (g, s)
    };
    let lats: Vec<f64> = [-90.0f64, 0.0, 90.0]
        .iter()
        .map(|x| x.to_radians())
        .collect();
    let range = |v: &[Vec<(f64, Option<f64>)>], k: usize| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                (a.min(r[k].0), b.max(r[k].0))
            })
    };
    let (g, s) = run("7.5", "1.091");
    let b = field(Quantity::Peak, &g, &s, &lats);
    let (south, north) = (range(&b, 0), range(&b, 2));
    eprintln!(
        "point b: south pole {south:?}, north pole {north:?}, equator {:?} W/m^2",
        range(&b, 1)
    );
    assert!(north.1 - north.0 > 100.0 && south.1 - south.0 > 100.0);
    let (g, s) = run("52.5", "0.6");
    let h = field(Quantity::Peak, &g, &s, &lats);
    assert!(
        h.iter().all(|r| r[0].0 > r[1].0 && r[2].0 > r[1].0),
        "poles above the equator"
    );
    let (south, north) = (range(&h, 0), range(&h, 2));
    eprintln!(
        "Prot 0.6 d, eps0 52.5: south pole {south:?}, north pole {north:?}, equator {:?} W/m^2",
        range(&h, 1)
    );
    // The obliquity's own part: the north pole's peak at the first orbit, over the run's
    // obliquity range.
    let (lo, hi) = g
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x.obliquity_rad), b.max(x.obliquity_rad))
        });
    let at = |obl: f64| {
        let g0 = Geometry {
            obliquity_rad: obl,
            ..g[0]
        };
        milank::analysis::insolation::peak_daily_w_m2(s[0], &g0, lats[2]).0
    };
    let obl_part = at(hi) - at(lo);
    eprintln!(
        "obliquity {:.1}-{:.1} deg alone: {obl_part:.1} W/m^2 at the north pole",
        lo.to_degrees(),
        hi.to_degrees()
    );
    assert!((20.0..100.0).contains(&obl_part), "{obl_part}");
}

/// The command on a run output: the files, the long-form columns the scripts depend on, the
/// flux from the run's case (f's 573.18 W/m^2), and the required argument forms.
#[test]
fn insolation_command_writes_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_milank");
    let case =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/cases/kepler62_A.toml");
    let run = tmp.path().join("run");
    let st = std::process::Command::new(exe)
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
            "--quiet",
            "--years",
            "20000",
        ])
        .status()
        .unwrap();
    assert!(st.success());
    for (q, extra, col) in [
        ("daily", vec!["--solar-longitude", "90"], "insolation_w_m2"),
        ("peak", vec![], "insolation_w_m2"),
        ("annual", vec![], "insolation_w_m2"),
        ("summer_energy", vec!["--threshold", "150"], "energy_gj_m2"),
    ] {
        let out = tmp.path().join(q);
        let mut args = vec![
            "insolation",
            run.to_str().unwrap(),
            "--body",
            "f",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--latitudes",
            "-90:90:19",
            "--quantity",
            q,
        ];
        args.extend(extra.iter());
        let o = std::process::Command::new(exe)
            .args(&args)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{q}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let csv = std::fs::read_to_string(out.join("insolation.csv")).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(
            header.starts_with(&format!("time_yr,latitude_deg,{col}")),
            "{header}"
        );
        assert_eq!(csv.lines().count(), 1 + 201 * 19);
        for f in [
            "climate.csv",
            "insolation.svg",
            "insolation.png",
            "insolation.json",
        ] {
            assert!(out.join(f).is_file(), "{q}: {f}");
        }
        let png = std::fs::read(out.join("insolation.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
    let climate = std::fs::read_to_string(tmp.path().join("peak/climate.csv")).unwrap();
    let first: Vec<&str> = climate.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[5], "573.18", "the flux of the case");
    // daily needs its position; a latitude outside [-90, 90] is refused.
    let o = std::process::Command::new(exe)
        .args([
            "insolation",
            run.to_str().unwrap(),
            "--body",
            "f",
            "--out",
            tmp.path().join("x").to_str().unwrap(),
            "--quantity",
            "daily",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = std::process::Command::new(exe)
        .args([
            "insolation",
            run.to_str().unwrap(),
            "--body",
            "f",
            "--out",
            tmp.path().join("x").to_str().unwrap(),
            "--latitudes",
            "-100:90:3",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// A case's `[insolation]` makes `run` write `<body>_insolation.csv`: the same table as the
/// `insolation` command gives on that run, to 1e-12 (the command reads the angles back from
/// the CSV in degrees: varpi + psi differs by rounding); a case without a flux is refused
/// before the run.
#[test]
fn run_writes_the_insolation_of_its_case() {
    let tmp = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_milank");
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/cases/kepler62_A.toml"),
    )
    .unwrap();
    let case = tmp.path().join("k62.toml");
    std::fs::write(
        &case,
        format!("{base}\n[insolation]\nquantity = \"daily\"\nsolar_longitude_deg = 90.0\nlatitudes_deg = [60, 70, 3]\n"),
    )
    .unwrap();
    let run = tmp.path().join("run");
    let o = std::process::Command::new(exe)
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
            "--quiet",
            "--years",
            "5000",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let from_run = std::fs::read_to_string(run.join("f_insolation.csv")).unwrap();
    let cmd = tmp.path().join("cmd");
    let o = std::process::Command::new(exe)
        .args([
            "insolation",
            run.to_str().unwrap(),
            "--body",
            "f",
            "--out",
            cmd.to_str().unwrap(),
            "--quiet",
            "--quantity",
            "daily",
            "--solar-longitude",
            "90",
            "--latitudes",
            "60:70:3",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let from_cmd = std::fs::read_to_string(cmd.join("insolation.csv")).unwrap();
    assert_eq!(from_run.lines().count(), from_cmd.lines().count());
    assert_eq!(from_run.lines().next(), from_cmd.lines().next());
    for (a, b) in from_run.lines().zip(from_cmd.lines()).skip(1) {
        for (x, y) in a.split(',').zip(b.split(',')) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{a} vs {b}");
        }
    }
    // Without flux_w_m2 nor luminosity_lsun: refused, nothing written.
    std::fs::write(
        &case,
        format!(
            "{}\n[insolation]\nquantity = \"peak\"\n",
            base.replace("flux_w_m2 = 573.18", "")
        ),
    )
    .unwrap();
    let o = std::process::Command::new(exe)
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            tmp.path().join("none").to_str().unwrap(),
            "--quiet",
            "--years",
            "5000",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("luminosity_lsun"));
    assert!(!tmp.path().join("none").exists());
}

/// The argument checks of the library (issue 23 items 6 and 12), at their edges: a year of
/// 0 s is refused (the bound is > 0), a threshold of 0 W/m^2 accepted (>= 0); latitudes
/// strictly decreasing are as good as increasing, a repeated one is refused.
#[test]
fn insolation_argument_checks_at_their_edges() {
    use milank::analysis::insolation::{check_field, QuantityName};
    let year = 365.25 * 86400.0;
    assert!(QuantityName::Peak.quantity(None, None, 275.0, 0.0).is_err());
    assert!(QuantityName::Peak.quantity(None, None, 275.0, year).is_ok());
    assert!(QuantityName::SummerEnergy
        .quantity(None, None, 0.0, year)
        .is_ok());
    assert!(QuantityName::SummerEnergy
        .quantity(None, None, -1e-9, year)
        .is_err());
    let (a, f) = ([1.0, 1.0], [1361.0, 1361.0]);
    assert!(check_field(&a, &f, &[-90.0, 0.0, 90.0]).is_ok());
    assert!(check_field(&a, &f, &[90.0, 0.0, -90.0]).is_ok());
    assert!(check_field(&a, &f, &[90.0, 0.0, 0.0]).is_err());
    assert!(check_field(&a, &f, &[0.0, 0.0]).is_err());
}

/// `evaluate`, the one entry the command and the Python package use, gives each quantity's
/// own function's value (bit for bit) and the solar longitude it refers to; and the
/// climatic precession is e sin(varpi). (evaluate -> constant and climatic_precession -> 1.0
/// survived the mutation sample, shard 14/26, before this test.)
#[test]
fn evaluate_gives_each_quantitys_value_and_longitude() {
    use milank::analysis::insolation::{evaluate, Quantity};
    let g = Geometry {
        e: 0.1,
        obliquity_rad: 0.5,
        varpi_rad: 2.0,
    };
    assert_eq!(g.climatic_precession(), 0.1 * 2.0f64.sin());
    let (s, lat) = (1361.0, 0.7);
    let l = 1.2;
    assert_eq!(
        evaluate(Quantity::DailyAtLongitude(l), s, &g, lat),
        (daily_mean_w_m2(s, &g, lat, l), Some(l))
    );
    let lf = solar_longitude_at(&g, 0.3);
    assert_eq!(
        evaluate(Quantity::DailyAtFraction(0.3), s, &g, lat),
        (daily_mean_w_m2(s, &g, lat, lf), Some(lf.rem_euclid(TAU)))
    );
    let (pv, pl) = peak_daily_w_m2(s, &g, lat);
    assert_eq!(evaluate(Quantity::Peak, s, &g, lat), (pv, Some(pl)));
    assert_eq!(
        evaluate(Quantity::Annual, s, &g, lat),
        (annual_mean_w_m2(s, &g, lat), None)
    );
    assert_eq!(
        evaluate(Quantity::CaloricSummer, s, &g, lat),
        (caloric_half_year_w_m2(s, &g, lat, Season::Summer), None)
    );
    assert_eq!(
        evaluate(Quantity::CaloricWinter, s, &g, lat),
        (caloric_half_year_w_m2(s, &g, lat, Season::Winter), None)
    );
    let q = Quantity::SummerEnergy {
        threshold_w_m2: 300.0,
        year_s: 3.15576e7,
    };
    assert_eq!(
        evaluate(q, s, &g, lat),
        (summer_energy_gj_m2(s, &g, lat, 300.0, 3.15576e7), None)
    );
    // The values differ from each other (a dispatch to the wrong function fails).
    let vals: Vec<f64> = [
        Quantity::Annual,
        Quantity::CaloricSummer,
        Quantity::CaloricWinter,
        Quantity::Peak,
    ]
    .into_iter()
    .map(|q| evaluate(q, s, &g, lat).0)
    .collect();
    for i in 0..vals.len() {
        for j in 0..i {
            assert!(vals[i] != vals[j], "{vals:?}");
        }
    }
}
