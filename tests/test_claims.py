"""Every claim of the reproduction table can fail: for each row, its inputs are moved along one
lever (a shift, a scale of the spread, a flat W, ...) and the row is built just inside and
just beyond the point where its rule's threshold lies; the verdict changes between the two,
and at that point the rule's statistic sits on its threshold.  The evidence is the shipped ten
points (reference/paper_points/), fitted as a campaign, with synthetic tables where a row reads
a study the ten points do not have."""
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from conftest import ROOT

from siloflow.claims import BEYOND, CLAIMS, PAPER
from siloflow.paper_points import read_reference
from siloflow.reproduction import column_from_datasets, reproduction_frame
from siloflow.verdicts import AGREES, DIFFERS, NOT_RESOLVED, pair_level

BY_KEY = {c.key: c for c in CLAIMS}


@pytest.fixture(scope="module")
def base():
    """The shipped ten points' seed 1 as a column, with a seed scatter of W of 3 % and
    synthetic studies: an effective-size table, per-chi_f saturation levels, a sensitivity
    table and the three codes' flow rates."""
    points = read_reference(ROOT / "reference/paper_points")
    col = column_from_datasets("campaign", {c: points.datasets[c].sel(seed=[1]) for c in ("A", "B")}, "points.csv",
                               w_scatter=0.03)
    constants = dict(col.constants)
    for chi, v in zip((0.0, 0.25, 0.5, 0.75, 1.0), (0.60, 0.61, 0.62, 0.61, 0.60)):
        constants[f"saturation_phi_inf_A_chi{chi:g}"] = dict(quantity="saturation_phi_inf", case="A", chi_f=chi,
                                                             value=v, error=0.01)
    effective = pd.DataFrame([
        dict(definition=d, model=m, rms=0.04, rms_minus_d43=x, rms_minus_d43_err=0.005)
        for d, x in (("d43", 0.0), ("d32", -0.004), ("d10", 0.02)) for m in ("eq8", "beverloo")])
    sensitivity = pd.DataFrame([
        dict(factor=f, level=str(lv), W_rel=w, W_rel_err=0.02)
        for f, lv, w in (("fill_height", 1.5, 0.01), ("silo_width", 3, -0.02), ("tangential_cap", "total", 0.03),
                         ("friction", 0.3, 0.11))])
    peers = pd.DataFrame([dict(code=c, W_kg_s=w, W_err_kg_s=e, W_over_eq8=w / 0.0429, W_over_eq8_err=e / 0.0429)
                          for c, w, e in (("silodem", 0.0340, 0.0006), ("LIGGGHTS", 0.0345, 0.0006),
                                          ("YADE", 0.0338, 0.0008))])
    return replace(col, constants=constants, effective=effective, sensitivity=sensitivity, peers=peers)


def _runs(col, q, f, where=None):
    """col with runs[q] replaced by f(runs) on the rows where ``where(runs)`` holds."""
    t = col.runs.copy()
    mask = np.ones(len(t), bool) if where is None else where(t).to_numpy()
    t.loc[mask, q] = f(t[mask])
    return replace(col, runs=t)


def _shift(q, where=None):
    return lambda col, x: _runs(col, q, lambda t: t[q] + x, where)


def _spread(q, where=None):
    """Deviations of q from its mean over the selected rows scaled by x."""
    def lever(col, x):
        return _runs(col, q, lambda t: t[q].mean() + x * (t[q] - t[q].mean()), where)
    return lever


def _scale(q, where=None):
    return lambda col, x: _runs(col, q, lambda t: t[q] * x, where)


def _constant(name, f):
    def lever(col, x):
        c = dict(col.constants)
        c[name] = dict(c[name], value=f(c[name]["value"], x))
        return replace(col, constants=c)
    return lever


def _table(attr, q, f, where):
    def lever(col, x):
        t = getattr(col, attr).copy()
        m = where(t)
        t.loc[m, q] = f(t.loc[m, q], x)
        return replace(col, **{attr: t})
    return lever


def _w_linear(col, x):
    """W of every (case, R) made W_mean (1 + x chi_f): flat at x = 0."""
    t = col.runs.copy()
    t["W"] = t.groupby(["case", "R"]).W.transform("mean") * (1 + x * t.chi_f)
    return replace(col, runs=t)


def _eq7_towards_paper(col, x):
    """phi_inf and alpha moved from the paper's (x = 0) to the fitted ones (x = 1)."""
    c = dict(col.constants)
    for name, paper in (("phi_inf", 0.638), ("alpha", 8.524)):
        c[name] = dict(c[name], value=paper + x * (c[name]["value"] - paper))
    return replace(col, constants=c)


def _phic_spread(col, x):
    c = dict(col.constants)
    names = [n for n, v in c.items() if v.get("quantity") == "phi_c_nu4" and v.get("case") == "A"]
    mean = np.mean([c[n]["value"] for n in names])
    for n in names:
        c[n] = dict(c[n], value=mean + x * (c[n]["value"] - mean))
    return replace(col, constants=c)


def _saturation_spread(col, x):
    c = dict(col.constants)
    names = [n for n, v in c.items() if v.get("quantity") == "saturation_phi_inf"]
    for n in names:
        c[n] = dict(c[n], value=0.61 + x * (c[n]["value"] - 0.61))
    return replace(col, constants=c)


A = lambda t: t.case == "A"                                          # noqa: E731
B_MIX = lambda t: (t.case == "B") & (t.chi_f > 0)                    # noqa: E731

#: claim key -> (lever(col, x), x at one verdict, x at the other)
LEVERS = {
    "w_rises": (_w_linear, 0.0, 0.5),
    "w_ratio": (_scale("W", lambda t: (t.case == "A") & (t.chi_f == 1)), 1.0, 1.3),
    "phi_b_range": (_spread("phi_B", lambda t: t.case == "B"), 1.0, 0.0),
    "beverloo_collapse": (_table("effective", "rms", lambda v, x: v * x, lambda t: t.model == "beverloo"), 1.0, 3.0),
    "velocity_exponent": (_shift("a"), 0.0, 0.1),
    "centre_velocity": (_shift("vc"), 0.0, 0.1),
    "vc_same_A": (_spread("vc", A), 1.0, 0.0),
    "vc_same_B": (_spread("vc", B_MIX), 1.0, 0.0),
    "vc_b0": (_scale("vc", lambda t: (t.case == "B") & (t.chi_f == 0)), 1.0, 1.09),
    "species_profiles": (_scale("vc_coarse", lambda t: t.chi_f == 0.5), 1.0, 1.1),
    "inertia_size": (lambda col, x: _spread("vc", B_MIX)(_scale("vc", B_MIX)(col, x), 0.1), 1.0, 1.012),
    "no_segregation": (_shift("fine_ratio"), -0.0113, 0.0),
    "phi_exponent": (_shift("inv_nu"), 0.0, 0.3),
    "phi_shape": (_spread("inv_nu", A), 1.0, 0.0),
    "phi_c_depends": (_phic_spread, 1.0, 0.0),
    "saturation_same": (_saturation_spread, 1.0, 5.0),
    "eq7_curve": (_eq7_towards_paper, 1.0, 0.0),
    "alpha_ten": (_constant("alpha", lambda v, x: v + x), 0.0, 4.0),
    "eq8_level": (_shift("w_eq8"), 0.0, 0.18),
    "eq8_collapse": (_constant("eq8_rms_deviation", lambda v, x: v * x), 1.0, 5.0),
    "effective_size": (_table("effective", "rms_minus_d43", lambda v, x: v * x, lambda t: t.definition == "d32"),
                       1.0, 5.0),
    "open_choices": (_table("sensitivity", "W_rel", lambda v, x: v * x, lambda t: t.factor == "tangential_cap"),
                     1.0, 3.0),
    "peer_codes": (_table("peers", "W_kg_s", lambda v, x: v * x, lambda t: t.code == "YADE"), 1.0, 1.1),
}


def _verdict(key, col):
    m = BY_KEY[key].measure(col)
    return None if m is None else m.outcome.verdict


def _flip(key, col, lever, x0, x1, steps=60):
    """(x just before, x just after) the verdict changes between x0 and x1 (bisection)."""
    v0, v1 = _verdict(key, lever(col, x0)), _verdict(key, lever(col, x1))
    assert v0 != v1, f"{key}: the lever gives {v0!r} at both ends ({x0}, {x1})"
    for _ in range(steps):
        mid = 0.5 * (x0 + x1)
        if _verdict(key, lever(col, mid)) == v0:
            x0 = mid
        else:
            x1 = mid
    return x0, x1


def test_every_claim_has_a_lever():
    assert set(LEVERS) == set(BY_KEY), "a claim without a lever in this test cannot be shown to fail"


@pytest.mark.parametrize("key", sorted(LEVERS))
def test_each_row_flips_between_inputs_just_inside_and_just_beyond_its_rule(base, key):
    """The row itself (reproduction_frame) says one verdict at one side of the flip and
    another at the other, the two inputs less than 1e-6 apart on the lever."""
    lever, x0, x1 = LEVERS[key]
    lo, hi = _flip(key, base, lever, x0, x1)
    assert abs(hi - lo) < 1e-6 * max(1.0, abs(lo))
    rows = [reproduction_frame(lever(base, x), None, claims=[BY_KEY[key]]).iloc[0] for x in (lo, hi)]
    assert rows[0].campaign_verdict != rows[1].campaign_verdict
    assert {rows[0].campaign_verdict, rows[1].campaign_verdict} <= {AGREES, DIFFERS, NOT_RESOLVED}
    assert rows[0].points == "-" and "campaign: " in rows[0].verdict


def test_value_rows_flip_where_the_pull_is_two(base):
    """For a value row the flip sits at paper + tolerance + 2 sigma of the measured error:
    V_c / sqrt(2 g R) shifted up by x, flipping at x = 1 + 2 e - m."""
    m = BY_KEY["centre_velocity"].measure(base)
    lo, hi = _flip("centre_velocity", base, LEVERS["centre_velocity"][0], 0.0, 0.1)
    assert lo == pytest.approx(1 + 2 * m.error - m.value, abs=1e-6)
    a = BY_KEY["alpha_ten"].measure(base)
    lo, _ = _flip("alpha_ten", base, LEVERS["alpha_ten"][0], 0.0, 4.0)
    assert lo == pytest.approx(10 + 2 + 2 * a.error - a.value, abs=1e-6)


def test_a_flat_w_does_not_pass_for_a_rise(base):
    """W set to its mean at every chi_f: the rise 'differs' (the errors resolve a rise of the
    experiments' size), and with errors ten times larger it is 'not resolved'."""
    flat = _w_linear(base, 0.0)
    assert _verdict("w_rises", flat) == DIFFERS
    big = _runs(flat, "W_err", lambda t: t.W_err * 10)
    assert _verdict("w_rises", replace(big, w_scatter=0.3)) == NOT_RESOLVED
    # one step falling by 3 sigma fails the rule even where the slope is positive
    t = base.runs.copy()
    k = t.index[(t.case == "A") & (t.chi_f == 0.5)][0]
    j = t.index[(t.case == "A") & (t.chi_f == 0.25)][0]
    t.loc[k, "W"] = t.loc[j, "W"] - 3 * math.hypot(t.loc[j, "W_err"], t.loc[k, "W_err"]) * 1.1
    assert _verdict("w_rises", replace(base, runs=t, w_scatter=math.nan)) == DIFFERS


def test_an_error_as_large_as_the_value_is_not_resolved(base):
    """1/nu with its per-run values spread so that the mean's error is 0.39: 'not resolved',
    not 'agrees', whatever the mean."""
    wide = _spread("inv_nu")(base, 12.0)
    m = BY_KEY["phi_exponent"].measure(wide)
    assert m.error > 0.0625 and m.outcome.verdict == NOT_RESOLVED


def test_the_same_evidence_gives_the_same_verdict_in_both_columns(base):
    """One rule per row: the same column as campaign and as ten points gives equal verdicts."""
    frame = reproduction_frame(base, replace(base, name="ten points"))
    both = frame[(frame.campaign_verdict != "") & (frame.points_verdict != "")]
    assert len(both) >= 18
    assert (both.campaign_verdict == both.points_verdict).all()


def test_every_claim_states_its_rule_and_origin():
    assert {c.origin for c in CLAIMS} == {PAPER, BEYOND}
    for c in CLAIMS:
        assert c.rule.split(":")[0] in {"value", "value, joint", "trend", "same", "different", "collapse"} \
            or c.origin == BEYOND, c.key
        assert c.figure and c.paper and c.claim


def test_the_papers_claims_each_have_a_row():
    """The claims the paper makes about its simulations and its fits (Secs. III, IV; Figs. 2-8)."""
    keys = {c.key for c in CLAIMS if c.origin == PAPER}
    assert keys >= {"w_rises", "w_ratio", "phi_b_range", "beverloo_collapse", "velocity_exponent", "centre_velocity",
                    "vc_same_A", "vc_same_B", "vc_b0", "species_profiles", "inertia_size", "no_segregation",
                    "phi_exponent", "phi_shape", "phi_c_depends", "saturation_same", "eq7_curve", "alpha_ten",
                    "eq8_level", "eq8_collapse"}
    assert {c.key for c in CLAIMS if c.origin == BEYOND} == {"effective_size", "open_choices", "peer_codes"}


def test_seeds_are_judged_one_by_one(base):
    """A column of two seeds: the per-seed verdicts are listed when they differ; the seed mean's
    error is the seeds' scatter where it is larger than the block errors."""
    from siloflow.claims import Column
    two = pd.concat([base.runs, base.runs.assign(seed=2, vc=base.runs.vc * 1.002)])
    col = Column("ten points", two, base.constants)
    cells = col.cells("vc", "A")
    assert (cells.n == 2).all()
    one = base.cells("vc", "A")
    assert (cells.error.values >= one.error.values / math.sqrt(2) - 1e-12).all()
    moved = replace(base, runs=base.runs.assign(seed=2, a=base.runs.a + 0.2))
    frame = reproduction_frame(None, col, {1: base, 2: moved}, claims=[BY_KEY["velocity_exponent"]])
    assert frame.points_seeds.iloc[0] == "1 agrees, 2 differs"
    assert "by seed: 1 agrees, 2 differs" in frame.verdict.iloc[0]
    same = reproduction_frame(None, col, {1: base, 2: base}, claims=[BY_KEY["velocity_exponent"]])
    assert "every seed agrees" in same.verdict.iloc[0]


def test_the_pair_level_counts_every_pair_of_a_row(base):
    m = BY_KEY["vc_same_A"].measure(base)
    assert f"of {pair_level(10):.2f} (10 pairs)" in m.outcome.statistic


def test_a_seed_without_every_point_is_not_judged_alone(tmp_path):
    """seed_columns leaves out a seed that lacks a point (still being run) instead of judging
    it on part of the points; the seed that has them all is kept."""
    import xarray as xr
    from siloflow.reproduction import seed_columns
    points = read_reference(ROOT / "reference/paper_points")
    a = points.datasets["A"].sel(seed=[1])
    two = xr.concat([a, a.sel(chi_f=[0.5, 1.0]).assign_coords(seed=[2])], dim="seed")
    datasets = {"A": two, "B": points.datasets["B"].sel(seed=[1])}
    col = column_from_datasets("ten points", datasets)
    assert col.seeds == (1, 2)
    assert sorted(seed_columns(col, datasets)) == [1]
