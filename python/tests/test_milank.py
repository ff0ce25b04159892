"""milank's Python API against its command line, on the shipped cases (the CLI's CSV
numbers are shortest round-trip, so float() recovers them exactly: results must be equal
bit for bit), bad input, and Ctrl-C."""

import csv
import os
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest

import milank

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CASES = os.path.join(ROOT, "validation", "cases")
K62 = os.path.join(CASES, "kepler62_A.toml")
BIN = os.environ.get("MILANK_BIN", os.path.join(ROOT, "target", "release", "milank"))


def cli(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True)


def cli_run(case, out, *extra):
    cli("run", case, "--out", out, "--quiet", "--force", *extra)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    return {h: np.array([float(r[i]) for r in body]) for i, h in enumerate(head)}


@pytest.mark.parametrize("case,model,years", [
    ("kepler62_A.toml", "ll2", "20000"), ("kepler62_A.toml", "rd4", "20000"),
    ("kepler62_A.toml", "nbody", "2000"), ("tsys.toml", "rd4", "20000"),
    ("solar_system.toml", "ll2", "20000"), ("earth_forced_precession.toml", "rd4", "20000"),
    ("mars_past.toml", "nbody", "-2000"),
])
def test_run_equals_the_cli_bit_for_bit(case, model, years):
    path = os.path.join(CASES, case)
    with tempfile.TemporaryDirectory() as d:
        cli_run(path, os.path.join(d, "o"), "--model", model, "--years", years)
        res = milank.run(path, model=model, years=float(years))
        for body in res.bodies:
            want = read_csv(os.path.join(d, "o", f"{body}.csv"))
            got = res.bodies[body]
            assert list(got) == list(want), body
            for col in want:
                assert np.array_equal(got[col], want[col]), (model, body, col)
        assert res.summary["model"] == model
        assert set(res.summary["bodies"]) == set(res.bodies)


def test_cases_from_text_dict_and_code_agree():
    text = open(K62).read()
    a = milank.run(K62, years=5000)
    b = milank.run(text, years=5000)
    assert np.array_equal(a.bodies["f"]["obliquity_deg"], b.bodies["f"]["obliquity_deg"])
    s = milank.System("two planets", star_mass_msun=1.0)
    s.add_body(name="b", mass_mearth=10, a_au=0.5, e=0.02, inc_deg=1, longa_deg=0, varpi_deg=0)
    s.add_body(name="c", mass_mearth=1, a_au=1.0, e=0.01, inc_deg=2, longa_deg=90,
               varpi_deg=30, radius_rearth=1.0)
    s.add_spin("c", obliquity_deg=23.5, rot_period_days=1.0, psi_plus_longa_deg=0.0)
    r = milank.run(s, model="ll2", years=1e4, output_years=100)
    assert r.bodies["c"]["obliquity_deg"].shape == (101,)
    r2 = milank.run(s.tables, model="ll2", years=1e4, output_years=100)
    assert np.array_equal(r.bodies["c"]["obliquity_deg"], r2.bodies["c"]["obliquity_deg"])


def test_a_malformed_case_raises_value_error_naming_key_and_range():
    s = milank.System("bad", star_mass_msun=1.0)
    s.add_body(name="b", mass_mearth=10, a_au=0.5, e=1.5, inc_deg=1, longa_deg=0, varpi_deg=0)
    with pytest.raises(ValueError) as e:
        milank.run(s.tables)
    assert 'body "b".e' in str(e.value) and "[0, 1)" in str(e.value)
    with pytest.raises(ValueError):
        milank.run({"name": "x"})
    with pytest.raises(ValueError):
        milank.run(K62, model="rk4")
    with pytest.raises(ValueError):
        milank.run(os.path.join(CASES, "no_such_case.toml"))


def test_eigen_and_map_equal_the_cli():
    e = milank.eigen(K62)
    out = cli("eigen", K62).stdout.strip().splitlines()[1:]
    g = np.array([float(l.split(",")[1]) for l in out])
    assert np.array_equal(e["g_arcsec_yr"], g)
    with tempfile.TemporaryDirectory() as d:
        cli("map", K62, "--body", "f", "--out", os.path.join(d, "m"), "--periods", "0.5:2:3",
            "--obliquities", "10:20:2", "--years", "3e5", "--quiet")
        want = read_csv(os.path.join(d, "m", "map.csv"))["amplitude_deg"].reshape(2, 3)
        # The CLI's log spacing: lo * (hi/lo)^(i/(n-1)).
        periods = [0.5 * (2.0 / 0.5) ** (i / 2) for i in range(3)]
        got = milank.obliquity_map(K62, "f", periods, [10.0, 20.0], years=3e5)
        assert got.shape == (2, 3)
        assert np.array_equal(got, want)


SCRIPT = """
import sys, time, milank
sys.stdout.write("started\\n"); sys.stdout.flush()
try:
    milank.run(sys.argv[1], model="nbody", years=1e7)
except KeyboardInterrupt:
    sys.stdout.write("interrupted %.6f\\n" % time.time()); sys.stdout.flush()
    sys.exit(0)
sys.exit(3)
"""


def test_ctrl_c_interrupts_a_long_nbody_run_within_a_second():
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, K62], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)
    t_sig = time.time()
    p.send_signal(signal.SIGINT)
    line = p.stdout.readline().split()
    assert p.wait(timeout=30) == 0
    assert line[0] == "interrupted"
    assert float(line[1]) - t_sig < 1.0, float(line[1]) - t_sig


def test_insolation_equals_the_cli():
    with tempfile.TemporaryDirectory() as d:
        cli_run(K62, os.path.join(d, "o"), "--years", "5000")
        cli("insolation", os.path.join(d, "o"), "--body", "f", "--out", os.path.join(d, "i"),
            "--quiet", "--quantity", "annual", "--latitudes", "-90:90:7")
        want = read_csv(os.path.join(d, "i", "insolation.csv"))["insolation_w_m2"].reshape(-1, 7)
    t, lats, got = milank.insolation(K62, "f", "annual", np.linspace(-90, 90, 7), years=5000)
    assert got.shape == want.shape == (51, 7)
    # The CLI reads the angles back from the CSV in degrees: equal to rounding.
    assert np.allclose(got, want, rtol=1e-12, atol=0)


def test_eigen_amplitudes_cassini_and_spectrum_equal_the_cli():
    e = milank.eigen(K62)
    out = cli("eigen", K62, "--body", "f").stdout.strip().splitlines()[1:]
    assert np.array_equal(e["inc_amplitude_deg"][4], np.array([float(l.split(",")[4]) for l in out]))
    c = milank.cassini(K62, "f", [0.5, 1.0, 2.0])
    want = cli("cassini", K62, "--body", "f", "--periods", "0.5:2:3").stdout
    assert np.array_equal(c["theta2_deg"], milank._parse_csv(want)["theta2_deg"], equal_nan=True)
    with tempfile.TemporaryDirectory() as d:
        cli_run(K62, os.path.join(d, "o"), "--years", "20000")
        res = milank.run(K62, years=20000)
        s_cli = milank._parse_csv(cli("spectrum", os.path.join(d, "o"), "--body", "f").stdout)
        for s in (milank.spectrum(res, "f"), milank.spectrum(os.path.join(d, "o"), "f")):
            assert np.array_equal(s["freq_arcsec_yr"], s_cli["freq_arcsec_yr"], equal_nan=True)
