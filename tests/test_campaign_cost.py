"""benchmarks/campaign_cost.py: a campaign's core-hours from a calibration, here the shipped
paper-points reduction (reference/paper_points/points.csv)."""
import copy
import sys

import pandas as pd
import pytest
import yaml

from conftest import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import campaign_cost  # noqa: E402

POINTS_CSV = ROOT / "reference" / "paper_points" / "points.csv"
PAPER_POINTS = yaml.safe_load((ROOT / "config" / "paper_points.yaml").read_text())


@pytest.fixture(scope="module")
def calibration():
    return campaign_cost.calibration(POINTS_CSV)


@pytest.fixture(scope="module")
def points():
    table = pd.read_csv(POINTS_CSV, comment="#")
    return table[(table.group == table.point) & (table.seed == table.seed.min())]


def point_as_campaign(row, **discharge) -> dict:
    """A campaign config of one run: the paper point of ``row`` at its R and chi_f, the
    start-up fixed at the point's measured window start (the estimate cannot predict the
    crossing-rate rule's), other discharge keys from ``discharge``."""
    spec = copy.deepcopy(PAPER_POINTS["points"][row.point]["spec"])
    case, R = spec.pop("case"), spec.pop("orifice_radius")
    spec["discharge"].pop("transient_rate_bin", None)
    spec["discharge"].update(transient_time=float(row.steady_start_s), **discharge)
    sweep = dict(silo_radius=spec.pop("silo_radius"), fill_height=spec.pop("fill_height"),
                 chi_f=[float(row.chi_f)], orifice_radius=[R], run=spec)
    return dict(campaign={case: sweep}, run=PAPER_POINTS["run"], seeds=[1])


def test_the_points_calibration_prices_each_point_at_its_own_cost(calibration, points):
    """Each of the ten points as a campaign of one run: its fill costs its fill job's CPU
    seconds (the same fill spec), its discharge its engine's seconds within 15 % (the flow rate
    is the measured one; in case B's mixtures fewer grains cross per kilogram than the bulk
    holds, so the estimate is short there: 0.87-0.94)."""
    assert len(points) == 10
    for row in points.itertuples():
        est = campaign_cost.estimate(point_as_campaign(row), calibration).set_index("kind")
        assert est.loc["fill", "core_hours"] * 3600 == pytest.approx(row.fill_job_cpu_s, rel=1e-9), row.name
        assert est.loc["run", "core_hours"] * 3600 == pytest.approx(row.run_wall_clock_s, rel=0.15), row.name
        assert est.loc["run", "sim_time_s"] == pytest.approx(row.steady_end_s, rel=0.15), row.name


def test_a_fill_scales_with_its_time_step(calibration, points):
    """Half the fill's time step: twice its particle-steps and core-hours."""
    row = next(points[(points.case == "A") & (points.chi_f == 0.5)].itertuples())
    config = point_as_campaign(row)
    halved = copy.deepcopy(config)
    halved["campaign"]["A"]["run"]["fill"]["dt_fraction"] /= 2
    one, two = (campaign_cost.estimate(c, calibration).set_index("kind").loc["fill"] for c in (config, halved))
    assert two.core_hours == pytest.approx(2 * one.core_hours, rel=1e-9)


def test_a_mixture_the_calibration_lacks_is_named(calibration, points):
    row = next(points[points.case == "A"].itertuples())
    config = point_as_campaign(row)
    config["campaign"]["A"]["chi_f"] = [0.3]
    with pytest.raises(SystemExit, match=r"no runs of case A, chi_f = 0.3"):
        campaign_cost.estimate(config, calibration)


def test_the_paper_scale_config_is_priced_from_the_shipped_points():
    """config/paper.yaml's every (case, chi_f) is a paper point, so the shipped reduction
    prices all of its 180 runs and 30 fills."""
    est = campaign_cost.main(["--config", str(ROOT / "config" / "paper.yaml"), "--calibration", str(POINTS_CSV)])
    assert (est.kind == "run").sum() == 180 and (est.kind == "fill").sum() == 30
    assert (est.core_hours > 0).all()
