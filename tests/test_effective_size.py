"""siloflow.effective_size: the definitions of a mixture's size, and the comparison that finds
the one a synthetic campaign was made with (Eq. 8 and Beverloo), with bootstrap errors."""
import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from conftest import plotted_points  # noqa: E402
from siloflow import effective_size as es  # noqa: E402
from siloflow import models  # noqa: E402

RADII = {"A": (1.0e-3, 1.5e-3), "B": (5.0e-3, 12.5e-3)}
CHIS = {"A": (0.0, 0.25, 0.5, 0.75, 1.0), "B": (0.0, 0.02, 0.06, 0.16, 1.0)}
RS = {"A": (6.5e-3, 8.5e-3, 10.5e-3, 12.5e-3), "B": (50e-3, 62.5e-3, 75e-3, 87.5e-3)}
RHO = {"A": 2400.0, "B": 10000.0}


def test_definitions():
    """d_43 is the paper's r_e, d_32 the volume-weighted harmonic mean, d_10 the number mean;
    all equal the grain radius for one species and are ordered d10 <= d20 <= d30 <= d32 <= d43."""
    r_f, r_c = RADII["B"]
    for chi in (0.02, 0.16, 0.5):
        r = {n: float(es.effective_radius(n, chi, r_f, r_c)) for n in es.DEFINITIONS}
        assert r["d43"] == pytest.approx(float(models.effective_radius(chi, r_f, r_c)), rel=1e-12)
        assert r["d32"] == pytest.approx(1 / (chi / r_f + (1 - chi) / r_c), rel=1e-12)
        n_f = (chi / r_f**3) / (chi / r_f**3 + (1 - chi) / r_c**3)
        assert r["d10"] == pytest.approx(n_f * r_f + (1 - n_f) * r_c, rel=1e-12)
        values = [r[n] for n in ("d10", "d20", "d30", "d32", "d43")]
        assert values == sorted(values) and values[0] < values[-1]
    for chi, r0 in ((0.0, r_c), (1.0, r_f)):
        for n in es.DEFINITIONS:
            assert float(es.effective_radius(n, chi, r_f, r_c)) == pytest.approx(r0, rel=1e-12)
    with pytest.raises(ValueError, match="definition 'd99' is not known; allowed: "):
        es.effective_radius("d99", 0.5, r_f, r_c)


def _campaign(truth, model):
    """per_run of both cases with W exactly Eq. 8 (phi_inf 0.6, alpha 6) or Beverloo
    (C 0.58, k 1.5, phi_B 0.6) in the effective radius ``truth``, 1 % errors."""
    rows = []
    for case, (r_f, r_c) in RADII.items():
        for chi in CHIS[case]:
            r_x = float(es.effective_radius(truth, chi, r_f, r_c))
            for R in RS[case]:
                rho = RHO[case]
                if model == "eq8":
                    W = float(models.flow_rate_eq8(R / r_x, rho, r_x, 0.6, 6.0))
                else:
                    W = float(models.beverloo(2 * R, 0.58, 1.5, rho * 0.6, 2 * r_x))
                rows.append(dict(case=case, chi_f=chi, R=R, W=W, W_err=0.01 * W, rho=rho, phi_B=0.6))
    return pd.DataFrame(rows)


@pytest.mark.parametrize("truth", ["d43", "d32", "d10"])
@pytest.mark.parametrize("model", ["eq8", "beverloo"])
def test_compare_finds_the_definition_the_flow_rates_were_made_with(truth, model):
    table = es.compare(_campaign(truth, model), RADII, n_boot=30)
    t = table[table.model == model].set_index("definition")
    assert t.rms.idxmin() == truth and t.rms[truth] < 1e-6
    others = t.drop(index=truth)
    assert (others.rms > 10 * t.rms[truth]).all() and (others.rms > 1e-3).all(), t.rms
    assert (others.rms_err > 0).all() and (t.n_boot > 20).all() and (t.n_runs == 40).all()
    # the paired difference with the paper's d_e: zero for d_e itself, of the sign of the truth
    assert t.rms_minus_d43["d43"] == 0 and t.rms_minus_d43_err["d43"] == 0
    if truth == "d43":
        assert (others.rms_minus_d43 > 3 * others.rms_minus_d43_err).all(), t
    else:
        assert t.rms_minus_d43[truth] < -3 * t.rms_minus_d43_err[truth], t
    if model == "eq8":
        assert t.phi_inf[truth] == pytest.approx(0.6, rel=1e-6) and t.alpha[truth] == pytest.approx(6.0, rel=1e-6)
    else:
        assert t.C[truth] == pytest.approx(0.58, rel=1e-6) and t.k[truth] == pytest.approx(1.5, rel=1e-6)


def test_constants_figure_and_bad_input(tmp_path):
    table = es.compare(_campaign("d43", "eq8"), RADII, n_boot=20)
    constants = es.to_constants(table)
    c = constants["eq8_rms_d32"]
    row = table[(table.model == "eq8") & (table.definition == "d32")].iloc[0]
    assert (c["quantity"], c["case"], c["value"], c["error"]) == ("eq8_rms_d32", None, row.rms, row.rms_err)
    assert constants["eq8_rms_d32_minus_d43"]["value"] == pytest.approx(row.rms - table[
        (table.model == "eq8") & (table.definition == "d43")].rms.iloc[0])
    assert "eq8_rms_d43_minus_d43" not in constants
    assert constants["beverloo_k_d43"]["value"] == table[(table.model == "beverloo")
                                                          & (table.definition == "d43")].k.iloc[0]
    fig = es.figure(tmp_path / "es.pdf", table)
    assert len(fig.axes) == 2 and fig.axes[0].get_title().endswith("smallest d43")
    eq8 = table[table.model == "eq8"].set_index("definition").reindex(list(es.DEFINITIONS))
    np.testing.assert_allclose(plotted_points(fig.axes[0])[:, 1], 100 * eq8.rms_minus_d43.values, rtol=1e-12)
    with pytest.raises(ValueError, match=r"no grain radii for case\(s\) \['B'\]"):
        es.compare(_campaign("d43", "eq8"), {"A": RADII["A"]})
    with pytest.raises(ValueError, match="3 runs with a steady flow and a bulk probe"):
        es.compare(_campaign("d43", "eq8").iloc[:3], RADII)
    assert math.isfinite(c["value"])
