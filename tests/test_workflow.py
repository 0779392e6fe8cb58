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
