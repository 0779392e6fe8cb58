"""Regression references over seeds (siloflow.reference) and the checks against them
(siloflow.checks.check_reference): bands of mean +- k SD sqrt(1 + 1/n) from the seeds, one line
per constant, per run and per case, a shift of a few SD fails naming what moved."""
import math

import numpy as np
import pandas as pd
import pytest

from siloflow import reference
from siloflow import checks
from siloflow.checks import PAPER_SEP

SEEDS = (1, 2, 3, 4, 5)
RUNS = [("A", 0.0, 0.0065), ("A", 0.5, 0.0065), ("A", 1.0, 0.0085), ("B", 0.16, 0.075)]



def reference_lines(*args):
    """The report lines of siloflow.checks.check_reference(*args)."""
    return [c.line() for c in checks.check_reference(*args)]

def _per_run(scale=1.0, seeds=SEEDS, case_scale=None):
    """Runs with W = W0 (1 + 0.004 z), z fixed per (run, seed); ``scale`` multiplies every W,
    ``case_scale`` {case: factor} those of one case."""
    rng = np.random.default_rng(7)
    z = rng.standard_normal((len(RUNS), max(SEEDS) + 1))
    rows = []
    for i, (case, chi, R) in enumerate(RUNS):
        for s in seeds:
            w = (0.01 + 0.01 * i) * (1 + 0.004 * z[i, s]) * scale * (case_scale or {}).get(case, 1.0)
            rows.append(dict(case=case, chi_f=chi, R=R, seed=s, W=w, W_err=0.002 * w))
    return pd.DataFrame(rows)


def _reference():
    per_run = _per_run()
    flows = reference.flow_rate_reference(per_run)
    per_seed = pd.DataFrame([dict(seed=s, name="phi_inf", quantity="phi_inf", case=None, chi_f=None,
                                  value=0.41 + 0.004 * (s - 3), error=0.01, published=0.638) for s in SEEDS])
    return dict(constants=reference.constant_reference(per_seed, ["phi_inf"]), flow_rates=flows,
                mean_ratio=reference.mean_ratio_reference(per_run, flows))


def test_reference_tables_are_the_seed_means_and_spreads():
    per_run = _per_run()
    ref = _reference()
    for row in ref["flow_rates"].itertuples():
        w = per_run[(per_run.case == row.case) & (per_run.chi_f == row.chi_f) & (per_run.R == row.R)].W
        assert row.W_mean == pytest.approx(w.mean()) and row.W_sd == pytest.approx(w.std(ddof=1))
        assert row.n_seeds == 5
    c = ref["constants"].iloc[0]
    assert (c["name"], c["mean"], c["n_seeds"], c["published"]) == ("phi_inf", pytest.approx(0.41), 5, 0.638)
    assert c["sd"] == pytest.approx(0.004 * math.sqrt(2.5))
    assert ref["mean_ratio"].case.tolist() == ["A", "B", "all"] and (ref["mean_ratio"]["mean"].abs() < 1e-12).all()
    lo, hi = checks.band(1.0, 0.1, 4, 4)
    assert (lo, hi) == (pytest.approx(1 - 0.4 * math.sqrt(1.25)), pytest.approx(1 + 0.4 * math.sqrt(1.25)))
    with pytest.raises(ValueError, match="run case A chi_f = 0 R = 0.0065 m: steady in 2 seeds"):
        reference.flow_rate_reference(_per_run(seeds=(1, 2)))


def test_every_seed_passes_and_a_shift_fails_naming_what_moved():
    """Each reference seed passes at k = 4; every W 5 % higher (about 12 SD of a run) fails every run
    and both case means and the mean over all runs; 5 % higher in case B only fails case B's
    lines and the mean over all runs; the constant
    line carries the paper's value in its own column; a run missing from per_run fails."""
    ref = _reference()
    constants = {"phi_inf": {"value": 0.41, "error": 0.01}}
    for s in SEEDS:
        lines = reference_lines(constants, _per_run(seeds=(s,)), ref, 4.0)
        assert all(ln.startswith("PASS") for ln in lines), lines
    assert lines[0].endswith(PAPER_SEP + "0.638") and "(seeds 0.41 +- 0.0063 SD, n = 5)" in lines[0]
    shifted = reference_lines(constants, _per_run(1.05, seeds=(1,)), ref, 4.0)
    failed = [ln for ln in shifted if ln.startswith("FAIL")]
    assert len(failed) == len(RUNS) + 3, shifted
    assert any(ln.startswith("FAIL W of case A chi_f = 0.5 R = 0.0065 m seed 1") for ln in failed)
    assert any(ln.startswith("FAIL mean W / reference - 1 over the 3 runs of case A = +5.") for ln in failed)
    only_b = reference_lines(constants, _per_run(seeds=(1,), case_scale={"B": 1.05}), ref, 4.0)
    assert [ln.split(" = ")[0] for ln in only_b if ln.startswith("FAIL")] == [
        "FAIL W of case B chi_f", "FAIL mean W / reference - 1 over the 1 runs of case B",
        "FAIL mean W / reference - 1 over the 4 runs of all cases"], only_b
    moved = reference_lines({"phi_inf": {"value": 0.45, "error": 0.01}}, _per_run(seeds=(1,)), ref, 4.0)
    assert moved[0].startswith("FAIL phi_inf = 0.45 +- 0.01, band [")
    missing = reference_lines(constants, _per_run(seeds=(1,)).iloc[1:], ref, 4.0)
    assert missing[1].startswith("FAIL W of case A chi_f = 0 R = 0.0065 m = nan") and "(run missing)" in missing[1]


def test_leave_one_out_measures_the_false_alarms_and_finds_an_odd_seed():
    """Each seed checked against the reference of the other four at k = 4: no failure on this
    synthetic campaign (without the block-error floor, seed 1 fails case A's mean ratio: four
    seeds gave that mean an SD of 0.03 % against the 0.12 % its runs' errors imply); a seed
    whose every W is 5 % higher fails, naming its runs, and more than any other."""
    per_seed = pd.DataFrame([dict(seed=s, name="phi_inf", quantity="phi_inf", case=None, chi_f=None,
                                  value=0.41 + 0.004 * (s - 3), error=0.01, published=0.638) for s in SEEDS])
    per_run = _per_run()
    out = reference.leave_one_out(per_seed, per_run, ["phi_inf"], 4.0)
    assert out.seed.tolist() == list(SEEDS) and (out.n_failed == 0).all(), out
    assert (out.n_checks == 1 + len(RUNS) + 3).all()
    odd = per_run.copy()
    odd.loc[odd.seed == 3, "W"] *= 1.05
    out = reference.leave_one_out(per_seed, odd, ["phi_inf"], 4.0).set_index("seed")
    assert out.n_failed[3] >= len(RUNS) and "W of case A chi_f = 0 R = 0.0065 m seed 3" in out.failed[3], out
    assert "over the 4 runs of all cases" in out.failed[3]
    assert out.drop(3).n_failed.max() < out.n_failed[3]
