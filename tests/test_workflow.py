"""The Snakemake workflow: the default and CI configs plan every rule; bad configs fail with
the offending key named."""
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def snakemake(*args, cwd=ROOT):
    return subprocess.run(["snakemake", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("config", ["config/config.yaml", "config/ci.yaml"])
def test_dry_run_plans_every_rule(config, tmp_path):
    """A dry run of a fresh copy plans fills, simulations, datasets, fits and every figure."""
    work = tmp_path / "wf"
    shutil.copytree(ROOT, work, ignore=shutil.ignore_patterns("results", ".snakemake", ".git", "__pycache__"))
    res = snakemake("-n", "--cores", "2", "--configfile", config, cwd=work)
    assert res.returncode == 0, res.stderr + res.stdout
    for rule in ("fill", "simulate", "aggregate", "fit", "contact_properties",
                 "fig1b", "fig1c", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8"):
        assert f"\n{rule} " in res.stdout, rule


def test_unknown_config_key_is_named(tmp_path):
    """Schema validation: an unknown key fails the workflow before any job, naming the key."""
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "config/ci.yaml").read_text() + "colour: red\n")
    res = snakemake("-n", "--cores", "1", "--configfile", str(bad))
    assert res.returncode != 0
    assert "colour" in res.stdout + res.stderr


def test_checker_fails_on_a_wrong_constant():
    """The constants checker names the constant, its value and its band when out of band,
    and checks the qualitative claims (W rising with chi_f)."""
    import pandas as pd
    from siloflow.checks import check_constants
    constants = {"phi_inf": {"value": 0.9, "error": 0.01}, "alpha": {"value": 8.0, "error": 1.0}}
    per_run = pd.DataFrame({"case": ["A"] * 2, "R": [0.01] * 2, "chi_f": [0.0, 1.0],
                            "W": [0.05, 0.03], "W_err": [0.001, 0.001]})
    lines = check_constants(constants, per_run, {}, {"phi_inf": [0.3, 0.75], "alpha": [3, 14], "nu": [1, 10]},
                            {"w_increases_with_chi_f": True})
    assert "FAIL phi_inf = 0.9 +- 0.01, band [0.3, 0.75]" in lines
    assert any(ln.startswith("PASS alpha") for ln in lines)
    assert any(ln.startswith("FAIL nu") and "missing" in ln for ln in lines)
    assert any(ln.startswith("FAIL W increases with chi_f") for ln in lines)


def test_ci_campaign_end_to_end(tmp_path):
    """The CI campaign on a fresh copy: every rule runs, every figure and constant is
    produced, the constants check passes; then '-R fit' refits without resimulating and a
    deleted figure is rebuilt alone."""
    work = tmp_path / "wf"
    shutil.copytree(ROOT, work, ignore=shutil.ignore_patterns("results", ".snakemake", ".git", "__pycache__"))
    res = subprocess.run(["snakemake", "--cores", "2", "--configfile", "config/ci.yaml"], cwd=work,
                         capture_output=True, text=True, timeout=1800)
    assert res.returncode == 0, res.stderr[-5000:]
    for name in ("fig1b", "fig1c", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8"):
        assert (work / "results/figures" / f"{name}.pdf").stat().st_size > 1000
        assert (work / "results/figures" / f"{name}.png").stat().st_size > 1000
    check = (work / "results/constants/check.txt").read_text()
    assert "FAIL" not in check and check.count("PASS") >= 8
    runs = sorted((work / "results/runs").rglob("*.nc"))
    stamps = [p.stat().st_mtime_ns for p in runs]
    res = subprocess.run(["snakemake", "--cores", "2", "--configfile", "config/ci.yaml", "-R", "fit"], cwd=work,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert [p.stat().st_mtime_ns for p in runs] == stamps
    (work / "results/figures/fig7.pdf").unlink()
    res = subprocess.run(["snakemake", "--cores", "2", "--configfile", "config/ci.yaml", "-n"], cwd=work,
                         capture_output=True, text=True, timeout=300)
    assert "fig7 " in res.stdout and "simulate " not in res.stdout and "fit " not in res.stdout
