"""The sensitivity study: its run table (siloflow.studies.sensitivity_table), the workflow
target on a tiny config end to end, and the per-level analysis (siloflow.sensitivity)."""
import copy
import json
import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from conftest import ROOT, copy_checkout, planned_jobs, plotted_points, snakemake
from siloflow.studies import sensitivity_table
from silodem.spec import load_spec
from silodem.summary import flow_rate

TINY = yaml.safe_load((ROOT / "config/sensitivity_ci.yaml").read_text())


def test_shipped_study_is_a_one_factor_scan_around_the_base_point():
    """config/sensitivity.yaml: case A, chi_f = 0.5, R' = 10, two seeds; every level a valid
    spec differing from the base in its own factor only; fill heights 0.65-3 silo diameters,
    R_S / R from 2.16 to 5, and every other factor of the study present."""
    study = yaml.safe_load((ROOT / "config/sensitivity.yaml").read_text())
    rows = sensitivity_table(study)
    base = load_spec(next(r["spec"] for r in rows if r["factor"] == "base"))
    assert base["case"] == "A" and base["chi_f"] == 0.5
    assert base.derived["R_over_r_e"] == pytest.approx(10.0)
    assert len(study["seeds"]) >= 2
    assert set(study["factors"]) == {"fill_height", "silo_width", "fill_protocol", "reinsertion", "friction",
                                     "wall_friction", "restitution", "tangential_cap", "contact_reading",
                                     "time_step", "polydispersity"}
    heights, widths = [], []
    for r in rows:
        spec = load_spec(r["spec"])
        if r["factor"] in ("base", "fill_height", "silo_width"):
            heights.append(spec.derived["fill_height_estimate_m"] / (2 * spec["silo_radius"]))
            widths.append(spec["silo_radius"] / spec["orifice_radius"])
    assert min(heights) == pytest.approx(0.65, rel=0.01) and max(heights) >= 3.0
    assert min(widths) <= 2.2 and max(widths) >= 5.0


def test_sensitivity_table_shares_fills_and_names_bad_levels():
    """One run per (level, seed), named factor-level_sSEED; a level that changes only the
    discharge (reinsertion) shares the base's fill; a level equal to the base point or with a
    bad value fails naming the factor and level."""
    rows = sensitivity_table(TINY)
    names = {r["name"] for r in rows}
    assert names == {f"{n}_s{s}" for n in ("base", "reinsertion-off", "friction-0.3") for s in (1, 2)}
    fills = {r["name"]: r["fill"] for r in rows}
    assert fills["reinsertion-off_s1"] == "base_s1" and fills["friction-0.3_s2"] == "friction-0.3_s2"
    same = copy.deepcopy(TINY)
    same["factors"]["friction"]["levels"]["0.55"] = {"contact": {"mu": 0.55}}
    with pytest.raises(ValueError, match="factor 'friction', level '0.55': the same run as the base"):
        sensitivity_table(same)
    bad = copy.deepcopy(TINY)
    bad["factors"]["friction"]["levels"]["-1"] = {"contact": {"mu": -1.0}}
    with pytest.raises(ValueError, match=r"factor 'friction', level '-1': 'contact.mu' = -1.0 must be >= 0"):
        sensitivity_table(bad)


def test_dry_run_plans_the_shipped_study(tmp_path):
    stats = planned_jobs(copy_checkout(tmp_path), "sensitivity")
    n_runs = len(sensitivity_table(yaml.safe_load((ROOT / "config/sensitivity.yaml").read_text())))
    assert stats["sensitivity_run"] == n_runs and stats["sensitivity_fill"] == n_runs - 2


def weighted_level_means(w, err):
    """Inverse-variance means over the seeds (axis 1) of W [kg/s] with block errors ``err``."""
    weight = 1.0 / err**2
    return (w * weight).sum(axis=1) / weight.sum(axis=1)


@pytest.mark.slow
def test_tiny_study_end_to_end(tmp_path):
    """`snakemake sensitivity` with config/sensitivity_ci.yaml on a fresh copy: the dataset,
    tables and figure are made; per-run W equals the run file's own flow rate; each level's
    relative change is the inverse-variance seed mean of W from its run files over the base's,
    minus 1, and the figure draws it; the drained level drained, every other reinserted; the
    CSV carries provenance; rebuilding the table does not rerun a simulation."""
    from siloflow import sensitivity_figure
    work = copy_checkout(tmp_path)
    cmd = ("--cores", "2", "sensitivity", "--config", "sensitivity_config=config/sensitivity_ci.yaml")
    res = snakemake(*cmd, cwd=work, timeout=1500)
    assert res.returncode == 0, res.stderr[-5000:]
    out = work / TINY["results_dir"]
    with xr.open_dataset(out / "sensitivity.nc") as ds:
        ds = ds.load()
    names = ("base", "reinsertion-off", "friction-0.3")
    assert list(ds.level.values) == ["base", "reinsertion: off", "friction: 0.3"]
    w, err = np.zeros((3, ds.sizes["seed"])), np.zeros((3, ds.sizes["seed"]))
    for i, name in enumerate(names):
        for j, seed in enumerate(ds.seed.values):
            with xr.open_dataset(out / "runs" / f"{name}_s{seed}.nc") as run:
                a = run.attrs
                sel = (run.direction.values < 0) & (run.crossing_time.values >= a["steady_start_s"])
                w[i, j], err[i, j], _ = flow_rate(run.crossing_time.values[sel], run.mass.values[sel],
                                                  a["steady_start_s"], a["steady_end_s"], TINY["analysis"]["blocks"])
            assert ds.W_run.values[i, j] == pytest.approx(w[i, j], rel=1e-12)
            draining = name == "reinsertion-off"
            assert (a["reinserted"] == 0) == draining and (a["drained"] > 0) == draining
    mean = weighted_level_means(w, err)
    np.testing.assert_allclose(ds.W_rel.values, mean / mean[0] - 1, rtol=1e-9, atol=1e-15)
    assert set(ds.status.values.ravel()) <= {"completed", "drained"}
    omega = w / (2400.0 * math.pi * math.sqrt(9.81) * 0.005**2.5)
    np.testing.assert_allclose(ds.omega_phi_c_run.values, omega, rtol=1e-12)
    fig = sensitivity_figure.sensitivity(tmp_path / "s.pdf", ds)
    (ax,) = [a for a in fig.axes if a.get_title().startswith("W")]
    assert np.allclose(np.sort(plotted_points(ax)[:, 0]), np.sort(100 * (mean[1:] / mean[0] - 1)))
    csv = (out / "sensitivity.csv").read_text()
    assert csv.startswith("# silodem_version") and "git_revision" in csv
    runs = sorted((out / "runs").glob("*.nc"))
    stamps = [p.stat().st_mtime_ns for p in runs]
    res = snakemake(*cmd, "-R", "sensitivity_table", cwd=work, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert [p.stat().st_mtime_ns for p in runs] == stamps


@pytest.mark.parametrize("name", ["sensitivity", "stiffness"])
def test_shipped_reference_results_match_the_study_and_draw(tmp_path, name):
    """reference/<study>/: every level of config/<study>.yaml (its copy config.yaml) with both
    seeds, each run's git revision recorded, W per level the mean of its runs, and the figure
    builds from the shipped dataset."""
    from siloflow import sensitivity_figure
    ref = ROOT / "reference" / name
    study = yaml.safe_load((ROOT / "config" / f"{name}.yaml").read_text())
    assert yaml.safe_load((ref / "config.yaml").read_text()) == study
    with xr.open_dataset(ref / "sensitivity.nc") as ds:
        ds = ds.load()
    expected = ["base"] + [f"{f}: {lv}" for f, spec in study["factors"].items() for lv in spec["levels"]]
    assert list(ds.level.values) == expected and list(ds.seed.values) == study["seeds"]
    runs = json.loads(ds.attrs["runs"])
    assert len(runs) == len(sensitivity_table(study)) and all(len(r["git_revision"]) >= 40 for r in runs)
    assert np.all(np.isfinite(ds.W_run.values)) and set(np.unique(ds.status.values)) <= {"completed", "drained"}
    w = ds.W_run.values
    assert np.all((ds.W.values >= w.min(axis=1) - 1e-12) & (ds.W.values <= w.max(axis=1) + 1e-12))
    assert (ref / "sensitivity.csv").read_text().startswith("# silodem_version")
    fig = sensitivity_figure.sensitivity(tmp_path / "s.pdf", ds)
    (ax,) = [a for a in fig.axes if a.get_title().startswith("W")]
    finite = np.isfinite(ds.W_rel.values[1:])
    assert np.allclose(np.sort(plotted_points(ax)[:, 0]), np.sort(100 * ds.W_rel.values[1:][finite]))


def test_default_case_b_grains_are_the_stiffness_studys_rigid_enough_level():
    """The default campaign's case-B contact is the stiffness study's level "100", the one at
    which the shipped reduction has W within two standard errors of the x 289.4 base, as at
    both fill heights measured there; at x 30, W is beyond them."""
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    study = yaml.safe_load((ROOT / "config/stiffness.yaml").read_text())
    assert config["campaign"]["B"]["run"]["contact"] == study["factors"]["stiffness"]["levels"]["100"]["contact"]
    table = pd.read_csv(ROOT / "reference/stiffness/sensitivity.csv", comment="#")
    table["pull"] = table.W_rel / table.W_rel_err
    pull = {(r.factor, str(r.level)): r.pull for r in table.itertuples()}
    assert abs(pull["stiffness", "100"]) < 2 and abs(pull["fill_height", "0.15"]) < 2 and abs(pull["fill_height", "0.3"]) < 2
    assert pull["stiffness", "30"] > 2
    assert config["campaign"]["B"]["fill_height"] == 0.15
