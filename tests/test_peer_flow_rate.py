"""benchmarks/peer_flow_rate.py: W of the kit's silo10k problem in three codes, and its shipped
reduction reference/peer_flow_rate/."""
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import peer_flow_rate as pfr  # noqa: E402

from siloflow.models import flow_rate_eq8  # noqa: E402

SHIPPED = ROOT / "reference" / "peer_flow_rate"
DT = 3.14992198914448e-06


def _shipped():
    lines = (SHIPPED / "flow_rate.csv").read_text().splitlines()
    head = [l[2:] for l in lines if l.startswith("#")]
    body = [l for l in lines if not l.startswith("#")]
    cols = body[0].split(",")
    rows = [dict(zip(cols, l.split(","))) for l in body[1:]]
    return head, cols, rows


def test_shipped_csv_is_self_consistent():
    """One row per code; W / Eq. 8 and its error recomputed from W with models.flow_rate_eq8;
    errors positive and below 3 % of W; provenance on the '#' lines."""
    head, cols, rows = _shipped()
    assert tuple(cols) == pfr.COLUMNS
    assert [r["code"] for r in rows] == [pfr.NAME[c] for c in pfr.CODES]
    eq8 = flow_rate_eq8(7.5e-3 / 1e-3, 2400.0, 1e-3)
    for r in rows:
        w, err = float(r["W_kg_s"]), float(r["W_err_kg_s"])
        assert float(r["W_over_eq8"]) == pytest.approx(w / eq8, rel=2e-5)
        assert float(r["W_over_eq8_err"]) == pytest.approx(err / eq8, rel=2e-5)
        assert 0 < err < 0.03 * w
        assert float(r["t_end_s"]) > float(r["t_start_s"]) > 0
        assert int(r["steady_crossings"]) > 0 and int(r["steps"]) * DT >= float(r["t_end_s"]) * (1 - 1e-5)
        assert float(r["particle_steps_per_s"]) > 0
        assert r["version"].startswith(r["code"])
        for key in ("command", "date", "git", "machine"):
            line = next(h for h in head if h.startswith(f"{r['code']}: {key}="))
            assert len(line.split("=", 1)[1]) > 4
        assert any(h.startswith(f"{r['code']}: command=python benchmarks/peer_flow_rate.py") for h in head)


def test_shipped_series_give_the_shipped_rows():
    """Each shipped series, reduced again by the script's rule and estimator, gives its row."""
    _, _, rows = _shipped()
    for code, r in zip(pfr.CODES, rows):
        meta, steps, t, net = pfr.read_series(SHIPPED / f"series_{code}.csv")
        assert meta["code"] == code and pfr.NAME[code] == r["code"] and int(steps[-1]) == int(r["steps"])
        assert np.all(np.diff(steps) == pfr.RECORD_STEPS)
        got = pfr.reduce_series(t, net)
        for k in ("t_start_s", "t_end_s", "W_kg_s", "W_err_kg_s", "W_over_eq8"):
            assert got[k] == pytest.approx(float(r[k]), rel=1e-5)
        assert got["steady_crossings"] == int(r["steady_crossings"])


def _synthetic(rate, ramp_s, total_steps, seed):
    """Net crossings every 1000 steps of a Poisson stream whose rate rises linearly from 0 to
    ``rate`` [1/s] over ``ramp_s`` and stays there."""
    rng = np.random.default_rng(seed)
    t = np.arange(0, total_steps + 1, pfr.RECORD_STEPS) * DT
    expected = np.where(t < ramp_s, 0.5 * rate * t**2 / ramp_s, rate * (t - 0.5 * ramp_s))
    counts = rng.poisson(np.diff(expected))
    return t, np.concatenate([[0], np.cumsum(counts)])


def test_the_estimator_recovers_a_known_rate():
    """A Poisson stream of 3400 grains/s after a 0.05 s ramp: the rule drops the ramp, W is the
    stream's rate within 3 errors, the error is Poisson's W / sqrt(N) within a factor 2 (with ten
    blocks the error itself scatters by 24 %)."""
    rate = 3400.0
    t, net = _synthetic(rate, 0.05, 400_000, seed=3)
    r = pfr.reduce_series(t, net)
    assert r["t_start_s"] >= 0.05
    w_true = rate * pfr.GRAIN_MASS
    assert abs(r["W_kg_s"] - w_true) < 3 * r["W_err_kg_s"]
    poisson = w_true / math.sqrt(r["steady_crossings"])
    assert poisson / 2 < r["W_err_kg_s"] < 2 * poisson
    assert r["W_over_eq8"] == pytest.approx(r["W_kg_s"] / flow_rate_eq8(7.5, 2400.0, 1e-3))


def test_an_exact_stream_gives_its_rate_over_whole_blocks():
    """Net crossings exactly rate * t from the first record: W = rate * m to rounding, the window
    ends at the last record that makes 10 whole blocks, and its crossings are counted."""
    t = np.arange(0, 127) * pfr.RECORD_STEPS * DT
    net = 10.0 * np.arange(127)
    w, err, (t0, t1, n) = pfr.flow_rate_series(t, net, start=4)
    assert w == pytest.approx(10.0 / (pfr.RECORD_STEPS * DT) * pfr.GRAIN_MASS, rel=1e-12)
    assert err == pytest.approx(0.0, abs=1e-12 * w)
    assert (t0, t1) == (t[4], t[124]) and n == 1200


def test_a_rate_still_rising_opens_no_window():
    t = np.arange(0, 61) * pfr.RECORD_STEPS * DT
    net = np.round(2e6 * t**2)          # rate rising linearly throughout
    assert pfr.steady_start_index(net) is None
    with pytest.raises(RuntimeError, match="still rising"):
        pfr.reduce_series(t, net)


def test_the_logs_parse_to_one_record_per_1000_steps():
    """LIGGGHTS's second run repeats the first one's last thermo row; YADE's final record
    repeats its last PyRunner record: each step is kept once."""
    log = """    Step              t    Atoms         KinEng         ncross            CPU 
       0              0    10000              0              0              0 
    1000    0.003149922    10000   7.195415e-06              0      1.6284356 
Loop time of 1.62848 on 1 procs for 1000 steps with 10000 atoms
    Step              t    Atoms         KinEng         ncross            CPU 
    1000    0.003149922    10000   7.195415e-06              0              0 
    2000    0.006299844    10000  9.0584395e-06              0       1.709566 
    3000    0.009449766    10000  7.8057046e-06              2      3.4382432 
Loop time of 3.43829 on 1 procs for 2000 steps with 10000 atoms
"""
    steps, t, net = pfr.parse_liggghts(log)
    assert list(steps) == [0, 1000, 2000, 3000] and list(net) == [0, 0, 0, 2]
    assert t[-1] == pytest.approx(0.009449766)
    hist = ("HIST iter time ncross walltime\nHIST 0 0.0 0 17.5\nHIST 1000 0.00314 0 18.0\n"
            "HIST 2000 0.0063 3 19.0\nHIST 2000 0.0063 3 19.1\n")
    steps, t, net = pfr.parse_yade(hist)
    assert list(steps) == [0, 1000, 2000] and list(net) == [0, 0, 3]


@pytest.mark.slow
def test_a_short_silodem_run_writes_a_series_and_a_reduction(tmp_path):
    """The script end to end on silodem alone (under a minute on one core)."""
    subprocess.run([sys.executable, str(ROOT / "benchmarks" / "peer_flow_rate.py"), "--codes", "silodem",
                    "--crossings", "150", "--out", str(tmp_path)], check=True, capture_output=True, text=True)
    meta, steps, t, net = pfr.read_series(tmp_path / "series_silodem.csv")
    assert meta["code"] == "silodem" and net[-1] > 150
    assert (tmp_path / "flow_rate.csv").read_text().count("\nsilodem,") == 1
