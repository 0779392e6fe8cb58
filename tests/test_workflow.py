"""The Snakemake workflow: the default and CI configs plan every rule; bad configs fail with
the offending key named."""
import subprocess

import pytest
from workflow_copy import ROOT, copy_checkout


def snakemake(*args, cwd=ROOT):
    return subprocess.run(["snakemake", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("config", ["config/config.yaml", "config/ci.yaml", "config/paper.yaml"])
def test_dry_run_plans_every_rule(config, tmp_path):
    """A dry run of a fresh copy plans fills, simulations, datasets, fits and every figure."""
    work = copy_checkout(tmp_path)
    res = snakemake("-n", "--cores", "2", "--configfile", config, cwd=work)
    assert res.returncode == 0, res.stderr + res.stdout
    for rule in ("fill", "simulate", "aggregate", "fit", "contact_properties",
                 "fig1b", "fig1c", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8"):
        assert f"\n{rule} " in res.stdout, rule


def test_default_campaign_covers_the_papers_sweep():
    """config/config.yaml: both cases, the paper's five chi_f each, R' = R / r_e spanning at
    least 4 to 12, and every run a valid silodem spec."""
    import yaml
    from silodem.campaign import run_spec, run_table
    from silodem.spec import load_spec
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    assert set(config["campaign"]) == {"A", "B"}
    assert config["campaign"]["A"]["chi_f"] == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert config["campaign"]["B"]["chi_f"] == [0.0, 0.02, 0.06, 0.16, 1.0]
    r_prime = [load_spec(run_spec(r["case"], config["campaign"][r["case"]], config["run"], float(r["chi"]),
                                  float(r["R"]), r["seed"])).derived["R_over_r_e"]
               for r in run_table(config)]
    assert min(r_prime) <= 4.0 + 1e-9 and max(r_prime) >= 12.0


def test_unknown_config_key_is_named(tmp_path):
    """Schema validation: an unknown key fails the workflow before any job, naming the key."""
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "config/ci.yaml").read_text() + "colour: red\n")
    res = snakemake("-n", "--cores", "1", "--configfile", str(bad))
    assert res.returncode != 0
    assert "colour" in res.stdout + res.stderr


def test_renamed_engine_key_is_named(tmp_path):
    """engine.dt_fraction (it only ever set the contact-property impacts' time step) fails the
    workflow naming its new name, engine.impact_dt_fraction."""
    bad = tmp_path / "old.yaml"
    bad.write_text((ROOT / "config/ci.yaml").read_text().replace("impact_dt_fraction:", "dt_fraction:"))
    res = snakemake("-n", "--cores", "1", "--configfile", str(bad))
    assert res.returncode != 0
    assert "'engine.dt_fraction' was renamed 'engine.impact_dt_fraction'" in res.stdout + res.stderr


def test_checker_fails_on_a_wrong_constant():
    """The constants checker names the constant, its value and its band when out of band,
    and checks the qualitative claims (W rising with chi_f)."""
    import pandas as pd
    from siloflow.checks import check_constants
    constants = {"phi_inf": {"value": 0.9, "error": 0.01, "published": 0.638}, "alpha": {"value": 8.0, "error": 1.0}}
    per_run = pd.DataFrame({"case": ["A"] * 2, "R": [0.01] * 2, "chi_f": [0.0, 1.0],
                            "W": [0.05, 0.03], "W_err": [0.001, 0.001]})
    lines = check_constants(constants, per_run, {}, {"phi_inf": [0.3, 0.75], "alpha": [3, 14], "nu": [1, 10]},
                            {"w_increases_with_chi_f": True})
    # the paper's value in its own last column, reported, not checked; '-' where it gives none
    assert "FAIL phi_inf = 0.9 +- 0.01, band [0.3, 0.75] | paper: 0.638" in lines
    assert "PASS alpha = 8 +- 1, band [3, 14] | paper: -" in lines
    assert any(ln.startswith("PASS alpha") for ln in lines)
    assert any(ln.startswith("FAIL nu") and "missing" in ln for ln in lines)
    assert any(ln.startswith("FAIL W increases with chi_f") for ln in lines)


def test_claims_without_data_fail():
    """A claim with nothing to check is a FAIL, not a PASS: no radius with two chi_f (or only
    NaN flow rates), no dataset of a listed case, no annulus with enough crossings inside
    r = R - r_c."""
    import pandas as pd
    from siloflow.checks import check_constants
    claims = {"w_increases_with_chi_f": True, "fine_fraction_max_pull": 4.0, "fine_fraction_cases": ["A"]}
    empty = pd.DataFrame(columns=["case", "R", "chi_f", "W", "W_err"])
    lines = check_constants({}, empty, {}, {}, claims)
    assert len(lines) == 2 and all(ln.startswith("FAIL") for ln in lines), lines
    assert "not checked" in lines[0] and "no annulus" in lines[1] and "case(s) A" in lines[1]
    one_chi = pd.DataFrame({"case": ["A", "A"], "R": [0.01, 0.02], "chi_f": [0.5, 0.5],
                            "W": [0.05, 0.1], "W_err": [0.001, 0.001]})
    nan_w = pd.DataFrame({"case": ["A"] * 2, "R": [0.01] * 2, "chi_f": [0.0, 1.0],
                          "W": [0.05, float("nan")], "W_err": [0.001, float("nan")]})
    for per_run in (one_chi, nan_w):
        (line,) = check_constants({}, per_run, {}, {}, {"w_increases_with_chi_f": True})
        assert line.startswith("FAIL W increases with chi_f: not checked"), line
    sparse = _fine_fraction_dataset([], n=19)          # below the 20 crossings an annulus needs
    (line,) = check_constants({}, empty, {"A": sparse}, {}, {"fine_fraction_max_pull": 4.0})
    assert line.startswith("FAIL fine fraction") and "no annulus" in line, line


def _run_checker(tmp_path, constants, bands):
    """workflow/scripts/check_constants.py in a subprocess, with the snakemake object it gets
    from Snakemake; returns the CompletedProcess."""
    import json
    import sys
    import pandas as pd
    (tmp_path / "constants.json").write_text(json.dumps({"constants": constants}))
    from silodem.provenance import write_csv_atomic
    write_csv_atomic(pd.DataFrame(columns=["case", "R", "chi_f", "W", "W_err"]), tmp_path / "per_run.csv")
    driver = tmp_path / "driver.py"
    driver.write_text(
        "import runpy, types\n"
        "ns = types.SimpleNamespace\n"
        "class Params(dict):\n"
        "    __getattr__ = dict.__getitem__\n"
        f"snakemake = ns(input=ns(constants={str(tmp_path / 'constants.json')!r}, "
        f"per_run={str(tmp_path / 'per_run.csv')!r}, datasets=[], reference=[]), "
        f"params=Params(bands={bands!r}, claims={{}}, band_sd=None), "
        f"log=[{str(tmp_path / 'check.log')!r}], output=ns(report={str(tmp_path / 'check.txt')!r}))\n"
        f"runpy.run_path({str(ROOT / 'workflow/scripts/check_constants.py')!r}, "
        "init_globals={'snakemake': snakemake})\n")
    return subprocess.run([sys.executable, str(driver)], capture_output=True, text=True, timeout=120)


def test_checker_script_exits_non_zero_naming_the_constant(tmp_path):
    """The workflow's check job on a wrong constants file exits non-zero, names the failing
    constant with its value and band, and writes no report; on a good one it exits 0."""
    bands = {"phi_inf": [0.3, 0.75], "alpha": [3, 14]}
    bad = _run_checker(tmp_path, {"phi_inf": {"value": 0.9, "error": 0.01}, "alpha": {"value": 8.0, "error": 1.0}},
                       bands)
    assert bad.returncode != 0
    assert "FAIL phi_inf = 0.9 +- 0.01, band [0.3, 0.75]" in bad.stderr and "alpha" not in bad.stderr, bad.stderr
    assert not (tmp_path / "check.txt").exists()
    good = _run_checker(tmp_path, {"phi_inf": {"value": 0.6, "error": 0.01}, "alpha": {"value": 8.0, "error": 1.0}},
                        bands)
    assert good.returncode == 0, good.stderr
    assert (tmp_path / "check.txt").read_text().count("PASS") == 2


def test_ci_campaign_end_to_end(tmp_path):
    """The CI campaign on a fresh copy: every rule runs, every figure and constant is
    produced (the paper points' comparison included), the constants check against the seed
    reference passes; then '-R fit' refits without resimulating, a deleted figure is rebuilt
    alone, and the effective-size target builds from the same runs."""
    import numpy as np
    import pandas as pd
    work = copy_checkout(tmp_path)
    res = subprocess.run(["snakemake", "--cores", "2", "--configfile", "config/ci.yaml"], cwd=work,
                         capture_output=True, text=True, timeout=1800)
    assert res.returncode == 0, res.stderr[-5000:]
    for name in ("fig1b", "fig1c", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8"):
        assert (work / "results/figures" / f"{name}.pdf").stat().st_size > 1000
        assert (work / "results/figures" / f"{name}.png").stat().st_size > 1000
    check = (work / "results/constants/check.txt").read_text()
    assert "FAIL" not in check and check.count("PASS") >= 3 + 27     # the claims, the reference's checks
    assert "PASS mean W / reference - 1 over the 15 runs of all cases" in check
    # the paper's ten simulations (reference/paper_points/), compared point by point
    comparison = (work / "results/constants/paper_points.csv").read_text()
    assert "W_over_eq8" in comparison and "W_ratio_fine_over_coarse" in comparison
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
    res = subprocess.run(["snakemake", "fig7", "--cores", "2", "--configfile", "config/ci.yaml"], cwd=work,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0 and (work / "results/figures/fig7.pdf").is_file()
    assert [p.stat().st_mtime_ns for p in runs] == stamps
    res = subprocess.run(["snakemake", "--configfile", "config/ci.yaml", "--report", "report.html"], cwd=work,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    # the effective-size comparison, its own target, from the same runs
    res = subprocess.run(["snakemake", "effective_size", "--cores", "2", "--configfile", "config/ci.yaml"], cwd=work,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    table = pd.read_csv(work / "results/effective_size/effective_size.csv", comment="#")
    assert len(table) == 10 and (table.n_runs == 15).all() and np.isfinite(table.rms).all()
    assert (work / "results/figures/effective_size.pdf").stat().st_size > 1000
    assert [p.stat().st_mtime_ns for p in runs] == stamps
    report = (work / "report.html").read_text(errors="replace")
    assert len(report) > 100_000
    for name in ("fig2", "fig7", "fig8", "constants"):
        assert name in report, name


#: 0.9 g: rigid grains' W scales as sqrt(g) (dimensional analysis), so every W falls by
#: 1 - sqrt(0.9) = 5.1 %; the analysis keeps the nominal g, so gamma = V_c^2 / (2 g R) falls by 10 %
LOW_GRAVITY = 0.9 * 9.81


def test_ci_campaign_with_a_tenth_less_gravity_fails_the_check_naming_what_moved(tmp_path):
    """The check can fail: the CI campaign with gravity 0.9 g (W -5.1 %, the physics of a
    code bug of that size) fails check_constants, naming the mean flow rate over all runs
    (-6.3 % measured) and gamma (-9.6 %); the unchanged campaign passes
    (test_ci_campaign_end_to_end)."""
    import xarray as xr
    import yaml
    work = copy_checkout(tmp_path)
    (work / "config/low_gravity.yaml").write_text(f"run: {{gravity: {LOW_GRAVITY}}}\n")
    res = subprocess.run(["snakemake", "--cores", "2", "--configfile", "config/ci.yaml", "config/low_gravity.yaml",
                          "--", "results/constants/check.txt"], cwd=work, capture_output=True, text=True, timeout=1800)
    assert res.returncode != 0 and "constants check failed" in res.stderr, res.stderr[-3000:]
    runs = list((work / "results/runs").rglob("*.nc"))
    assert len(runs) == 15
    for path in runs[:2]:                              # the overlay reached the runs
        assert yaml.safe_load(xr.open_dataset(path).attrs["spec_yaml"])["gravity"] == LOW_GRAVITY
    lines = (work / "results/logs/check_constants.log").read_text().splitlines()
    failed = sorted(set(ln for ln in lines if ln.startswith("FAIL")))      # the log repeats them in the error
    pooled = [ln for ln in failed if "mean W / reference - 1 over the 15 runs of all cases" in ln]
    assert len(pooled) == 1, lines
    shift = float(pooled[0].split(" = ")[1].split(" %")[0]) / 100
    assert -0.09 < shift < -0.02, pooled                 # -5.1 % expected, within the seed scatter
    assert any(ln.startswith("FAIL gamma = ") for ln in failed), failed
    assert not (work / "results/constants/check.txt").exists()


def _fine_fraction_dataset(excess_at, r_f=1e-3, r_c=1.5e-3, R=0.0085, nf=0.5, n=2000):
    """A one-run case dataset whose fine fraction equals nf except +15 % at the annuli
    excess_at (annuli of width r_f; the last one partial)."""
    import json
    import numpy as np
    import xarray as xr
    edges = np.append(np.arange(0.0, R, r_f), R)
    centres = 0.5 * (edges[1:] + edges[:-1])
    f = np.full(centres.size, nf)
    f[list(excess_at)] += 0.15
    shape = (1, 1, 1, centres.size)
    return xr.Dataset(
        {"fine_fraction": (("chi_f", "R", "seed", "annulus_f"), f.reshape(shape)),
         "n_crossings_f": (("chi_f", "R", "seed", "annulus_f"), np.full(shape, float(n))),
         "r_center_f": (("chi_f", "R", "seed", "annulus_f"), centres.reshape(shape)),
         "fine_number_fraction": (("chi_f", "R", "seed"), np.full((1, 1, 1), nf))},
        coords={"chi_f": [0.5], "R": [R], "seed": [1], "annulus_f": np.arange(centres.size)},
        attrs={"runs": json.dumps([{"case": "A"}]), "annulus_width_over_r_fine": 1.0, "r_fine_m": r_f,
               "r_coarse_m": r_c})


def test_fine_fraction_claim_ignores_the_rim_band_only():
    """The no-segregation claim passes with fines in excess only within r_c of the rim (where
    coarse centres cannot cross), fails with an excess inside, and skips unlisted cases."""
    import pandas as pd
    from siloflow.checks import check_constants
    claims = {"fine_fraction_max_pull": 4.0, "fine_fraction_cases": ["A"]}
    empty = pd.DataFrame(columns=["case", "R", "chi_f", "W", "W_err"])
    rim = check_constants({}, empty, {"A": _fine_fraction_dataset([7, 8])}, {}, claims)
    assert rim[0].startswith("PASS fine fraction") and "A rim 13.4" in rim[0], rim
    inner = check_constants({}, empty, {"A": _fine_fraction_dataset([3])}, {}, claims)
    assert inner[0].startswith("FAIL fine fraction") and "13.42 sigma" in inner[0], inner
    other = check_constants({}, empty, {"A": _fine_fraction_dataset([]),
                                        "B": _fine_fraction_dataset([3], r_f=5e-3, r_c=12.5e-3, R=0.075)},
                            {}, claims)
    assert other[0].startswith("PASS fine fraction") and "B inside 13.4" in other[0], other


@pytest.mark.parametrize("edit, pattern", [
    (lambda c: c["run"]["discharge"].update(steady_crosings=300),
     "the run spec of case=A chi_f=0 R=0.0065 seed=1 is invalid: unknown key 'discharge.steady_crosings'"),
    (lambda c: c["campaign"]["A"]["orifice_radius"].append(0.018),
     "the run spec of case=A chi_f=0 R=0.018 seed=1 is invalid: 'orifice_radius' = 0.018 m must be smaller "
     "than 'silo_radius' = 0.018 m"),
])
def test_run_specs_are_checked_when_the_workflow_is_planned(tmp_path, edit, pattern):
    """A typo inside 'run:' or an orifice as wide as the silo fails 'snakemake -n' (and a real
    run before any job, so no fill runs first), naming the run and the key."""
    import yaml
    work = copy_checkout(tmp_path)
    config = yaml.safe_load((work / "config/ci.yaml").read_text())
    edit(config)
    (work / "bad.yaml").write_text(yaml.safe_dump(config))
    for dry in (["-n"], []):
        res = snakemake(*dry, "--cores", "1", "--configfile", "bad.yaml", cwd=work)
        assert res.returncode != 0 and pattern in res.stdout + res.stderr, res.stdout + res.stderr
    assert not (work / "results").exists()


def test_exact_run_names_never_collide():
    """Orifice radii (or chi_f) that differ past the sixth digit get their own run paths
    (they shared one and a run was silently dropped), and the path gives back the exact value;
    the shipped configs keep their paths."""
    import yaml
    from silodem.campaign import fmt, run_table
    config = {"campaign": {"A": {"chi_f": [0.5, 0.50000001], "orifice_radius": [0.0123456, 0.01234561]}},
              "seeds": [1]}
    table = run_table(config)
    assert len({(r["chi"], r["R"]) for r in table}) == 4
    assert {float(r["R"]) for r in table} == {0.0123456, 0.01234561}
    assert fmt(1.0) == "1" and fmt(0.0875) == "0.0875" and fmt(1e-5) == "1e-05"
    for name in ("config", "ci", "paper"):
        for case in yaml.safe_load((ROOT / f"config/{name}.yaml").read_text())["campaign"].values():
            assert all(fmt(x) == f"{x:g}" for x in case["chi_f"] + case["orifice_radius"])


def test_job_errors_land_in_their_log(tmp_path):
    """A job that fails at run time (here a fill that cannot settle within fill.max_time) has
    its error in its log file, which was left empty before."""
    import yaml
    work = copy_checkout(tmp_path)
    config = yaml.safe_load((work / "config/ci.yaml").read_text())
    config["run"]["fill"] = {"max_time": 0.001}
    (work / "bad.yaml").write_text(yaml.safe_dump(config))
    res = snakemake("results/fills/B/chi0_s1.fill", "--cores", "1", "--configfile", "bad.yaml", cwd=work)
    assert res.returncode != 0
    log = (work / "results/logs/fill/B_chi0_s1.log").read_text()
    assert "silodem: error: the fill did not settle within fill.max_time = 0.001 s" in log, log


def test_killed_campaign_resumes_without_rerunning_finished_runs(tmp_path):
    """The workflow killed with SIGKILL (its whole process group) while the second of two
    runs is past its first checkpoint: after 'snakemake --unlock' the same command neither
    refills nor reruns the finished run, and the killed one resumes from its checkpoint."""
    import os
    import signal
    import time
    import yaml
    work = copy_checkout(tmp_path)
    config = yaml.safe_load((work / "config/ci.yaml").read_text())
    config["campaign"]["A"] = {"silo_radius": 0.012, "fill_height": 0.015, "chi_f": [1.0],
                               "orifice_radius": [0.0045, 0.005]}
    config["run"] = {"discharge": {"transient_time": 0.02, "steady_crossings": 150, "max_time": 1.0},
                     "checkpoint": {"interval_wall_s": 0.3}}
    (work / "tiny.yaml").write_text(yaml.safe_dump(config))
    runs = [work / f"results/runs/A/chi1_R{R}_s1.nc" for R in ("0.0045", "0.005")]
    args = ["snakemake", *[str(p.relative_to(work)) for p in runs], "--cores", "1", "--configfile", "tiny.yaml"]
    with open(tmp_path / "first.log", "w") as out:
        proc = subprocess.Popen(args, cwd=work, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)

    def second_started():
        done = [p for p in runs if p.exists()]
        return len(done) == 1 and any(p.with_name(p.name + ".checkpoint").exists() for p in runs if p not in done)
    deadline = time.monotonic() + 600
    while not second_started():
        assert proc.poll() is None, (tmp_path / "first.log").read_text()
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done = next(p for p in runs if p.exists())
    killed = next(p for p in runs if p is not done)
    stamps = {p: p.stat().st_mtime_ns for p in [done, work / "results/fills/A/chi1_s1.fill"]}
    assert subprocess.run(["snakemake", "--unlock", "--cores", "1", "--configfile", "tiny.yaml"], cwd=work,
                          capture_output=True).returncode == 0
    res = subprocess.run(args, cwd=work, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert killed.exists() and {p: p.stat().st_mtime_ns for p in stamps} == stamps
    assert "rule fill" not in res.stdout + res.stderr
    log = work / f"results/logs/simulate/A_chi1_R{killed.name.split('_R')[1].split('_s')[0]}_s1.log"
    assert "resuming from" in log.read_text()
