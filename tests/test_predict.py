"""siloflow predict: W of a mixture through an orifice from Eq. 8 and Beverloo, with errors
propagated from the fit covariance, warnings outside the fitted R', clear errors."""
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from siloflow import models, predict
from siloflow.models import G

GLASS = dict(r_fine=1.0e-3, r_coarse=1.5e-3, density=2400.0, chi_f=0.5)


def _constants(corr=0.0, corr_bev=0.0):
    c = {"phi_inf": (0.45, 0.01), "alpha": (5.5, 0.3), "phi_inf_alpha_correlation": (corr, math.nan),
         "R_prime_min": (4.0, math.nan), "R_prime_max": (12.0, math.nan), "beverloo_C": (0.46, 0.02),
         "beverloo_k": (1.2, 0.1), "beverloo_C_k_correlation": (corr_bev, math.nan), "phi_B_mean": (0.58, 0.005),
         "eq8_rms_deviation": (0.08, math.nan)}
    return {k: {"value": v, "error": e} for k, (v, e) in c.items()}


def _eq8(p, a, R=0.01):
    r_e = 1.25e-3
    return float(models.flow_rate_eq8(R / r_e, 2400.0, r_e, p, a))


def test_paper_eq8_value_no_error_and_range_warning():
    """With the paper's constants: W = rho pi sqrt(g) phi_inf (1 - exp(-R'/alpha)) r_e^(5/2)
    R'^(5/2) at r_e = chi_f r_f + (1 - chi_f) r_c; no error (the paper states none); a
    warning only outside the paper's R' = 4.33-19.5."""
    out = predict.predict_eq8(**GLASS, orifice_radius=0.01)
    r_e, x = 1.25e-3, 0.01 / 1.25e-3
    want = 2400 * math.pi * math.sqrt(G) * 0.638 * (1 - math.exp(-x / 8.524)) * r_e**2.5 * x**2.5
    assert out["W"] == pytest.approx(want, rel=1e-12) and out["R_prime"] == pytest.approx(8.0)
    assert math.isnan(out["W_err"]) and out["warnings"] == []
    far = predict.predict_eq8(**GLASS, orifice_radius=0.04)
    assert len(far["warnings"]) == 1 and "R' = R / r_e = 32 lies outside the range 4.33-19.5" in far["warnings"][0]


@pytest.mark.parametrize("corr", [-0.8, 0.0, 0.8])
def test_eq8_error_is_the_first_order_propagation_of_the_covariance(corr):
    """The error of W equals sqrt(J Sigma J^T) with finite-difference derivatives and the
    covariance of (phi_inf, alpha) built from their errors and correlation."""
    c = _constants(corr)
    out = predict.predict_eq8(**GLASS, orifice_radius=0.01, constants=c, where="test")
    p, a, h = 0.45, 5.5, 1e-6
    J = np.array([(_eq8(p + h, a) - _eq8(p - h, a)) / (2 * h), (_eq8(p, a + h) - _eq8(p, a - h)) / (2 * h)])
    cov = np.array([[0.01**2, corr * 0.01 * 0.3], [corr * 0.01 * 0.3, 0.3**2]])
    assert out["W"] == pytest.approx(_eq8(p, a), rel=1e-12)
    assert out["W_err"] == pytest.approx(math.sqrt(J @ cov @ J), rel=1e-5)
    assert out["warnings"] == []


def test_beverloo_value_error_and_no_flow():
    """Beverloo: W = C rho phi_B sqrt(g) d_e^(5/2) (D/d_e - k)^(5/2), error from C, k (with
    their correlation) and phi_B_mean's error; D/d_e <= k gives W = 0 with a warning."""
    c = _constants(corr_bev=-0.9)
    out = predict.predict_beverloo(**GLASS, orifice_radius=0.01, constants=c, where="test")
    d, D = 2.5e-3, 0.02

    def w(C, k, pb):
        return C * 2400 * pb * math.sqrt(G) * d**2.5 * (D / d - k) ** 2.5
    assert out["W"] == pytest.approx(w(0.46, 1.2, 0.58), rel=1e-12)
    h = 1e-7
    J = np.array([(w(0.46 + h, 1.2, 0.58) - w(0.46 - h, 1.2, 0.58)) / (2 * h),
                  (w(0.46, 1.2 + h, 0.58) - w(0.46, 1.2 - h, 0.58)) / (2 * h),
                  (w(0.46, 1.2, 0.58 + h) - w(0.46, 1.2, 0.58 - h)) / (2 * h)])
    cov = np.diag([0.02**2, 0.1**2, 0.005**2])
    cov[0, 1] = cov[1, 0] = -0.9 * 0.02 * 0.1
    assert out["W_err"] == pytest.approx(math.sqrt(J @ cov @ J), rel=1e-5)
    given = predict.predict_beverloo(**GLASS, orifice_radius=0.01, constants=c, where="test", phi_B=0.6)
    assert given["W"] == pytest.approx(w(0.46, 1.2, 0.6), rel=1e-12)
    tiny = predict.predict_beverloo(**dict(GLASS, chi_f=0.0), orifice_radius=1.6e-3, constants=c, where="test")
    assert tiny["W"] == 0.0 and any("Beverloo's law gives no flow" in x for x in tiny["warnings"])
    assert any("outside the range 4-12 of R' fitted in test" in x for x in tiny["warnings"])


def test_prediction_at_a_fitted_run_equals_the_fit_stage():
    """From the constants of fit_all on the synthetic campaign (tests/figure_data.py), the
    Eq. 8 prediction at each run's mixture and orifice equals the fit stage's W_eq8_fitted,
    inside the fitted R' range (no warning), with an error > 0."""
    import figure_data
    from siloflow.constants import fit_all
    constants, per_run, _ = fit_all(figure_data.datasets())
    for row in per_run.itertuples():
        p = figure_data.CASES[row.case]
        out = predict.predict_eq8(p["r_f"], p["r_c"], p["rho"], row.chi_f, row.R, constants, "synthetic")
        assert out["W"] == pytest.approx(row.W_eq8_fitted, rel=1e-12)
        assert out["warnings"] == [] and 0 < out["W_err"] < 0.1 * out["W"]


@pytest.mark.parametrize("change, message", [
    (dict(r_fine=2e-3), "r_fine = 0.002 m must not exceed r_coarse = 0.0015 m"),
    (dict(chi_f=1.5), "chi_f = 1.5 (fine mass fraction) must lie in [0, 1]"),
    (dict(density=-1.0), "density = -1.0 must be a finite number > 0"),
    (dict(orifice_radius=5e-4), "orifice_radius = 0.0005 m must be larger than r_fine = 0.001 m"),
])
def test_bad_input_is_named(change, message):
    args = dict(GLASS, orifice_radius=0.01) | change
    with pytest.raises(predict.PredictError, match=re.escape(message)):
        predict.predict_eq8(**args)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "siloflow", "predict", *args], capture_output=True, text=True,
                          timeout=300)


def test_cli_predicts_from_a_results_folder_and_fails_clearly(tmp_path):
    """'siloflow predict' with a results folder prints Eq. 8 and Beverloo with errors (JSON
    too), warns on stderr outside the fitted R', and ends bad input in one line, exit 2."""
    (tmp_path / "constants").mkdir()
    (tmp_path / "constants" / "constants.json").write_text(json.dumps({"constants": _constants()}))
    mix = ["--r-fine", "1e-3", "--r-coarse", "1.5e-3", "--density", "2400", "--chi-f", "0.5"]
    res = _cli(*mix, "--orifice-radius", "0.01", "--results", str(tmp_path))
    assert res.returncode == 0 and res.stderr == "", res.stderr
    lines = res.stdout.splitlines()
    assert lines[0].startswith("W (Eq. 8, constants of ") and " +- " in lines[0] and "R' = R / r_e = 8" in lines[0]
    assert lines[0].endswith("; the fitted runs scatter about the curve by 8.0 % rms"), lines[0]
    assert lines[1].startswith("W (Beverloo (Eq. 3), constants of ")
    res = _cli(*mix, "--orifice-radius", "0.03", "--results", str(tmp_path), "--json")
    doc = json.loads(res.stdout)
    assert [p["model"] for p in doc["predictions"]] == ["eq8", "beverloo"]
    assert doc["predictions"][0]["W"] == pytest.approx(_eq8(0.45, 5.5, R=0.03), rel=1e-12)
    assert "siloflow: warning: eq8: R' = R / r_e = 24 lies outside the range 4-12" in res.stderr
    paper = _cli(*mix, "--orifice-radius", "0.01", "--paper")
    assert paper.returncode == 0 and "kg/s (no error: the paper states no errors)" in paper.stdout
    for bad, text in ((["--orifice-radius", "0.01", "--results", str(tmp_path / "nowhere")], "not found"),
                      (["--orifice-radius", "0.0001", "--paper"], "must be larger than r_fine")):
        res = _cli(*mix, *bad)
        assert res.returncode == 2 and res.stderr.startswith("siloflow: error: ") and text in res.stderr, res.stderr
        assert "Traceback" not in res.stderr
