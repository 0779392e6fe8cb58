"""The Snakemake workflow: the default and CI configs plan every rule; bad configs fail with
the offending key named; the constants checker; and, in the end-to-end tier, the CI campaign
built once (tests/conftest.py: ci_campaign) and read by every test of its outputs, reruns of
one rule or one file, a killed campaign resumed, and a campaign with gravity lowered that the
check fails."""
import subprocess

import pytest

from conftest import ROOT, copy_checkout, planned_jobs, snakemake

RULES = ("fill", "simulate", "aggregate", "fit", "contact_properties", "effective_size", "reproduction", "captions",
         "fig1b", "fig1c", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8")


def check_lines(*args):
    """The report lines of siloflow.checks.check_constants(*args)."""
    from siloflow.checks import check_constants
    return [c.line() for c in check_constants(*args)]


@pytest.mark.parametrize("config", ["config/config.yaml", "config/ci.yaml", "config/paper.yaml"])

def test_dry_run_plans_every_rule(config, tmp_path):
    """The DAG of a fresh copy holds fills, simulations (one per run of the config), datasets,
    fits and every figure."""
    import yaml
    from siloflow.campaign import run_table
    work = copy_checkout(tmp_path)
    jobs = planned_jobs(work, "--configfile", config)
    assert all(jobs.get(rule, 0) >= 1 for rule in RULES), jobs
    layered = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    layered.update(yaml.safe_load((ROOT / config).read_text()))     # a --configfile's blocks replace
    assert jobs["simulate"] == len(run_table(layered))


def test_a_configfile_replaces_the_blocks_it_names(tmp_path):
    """A --configfile with only case A in its campaign plans case A's runs alone (Snakemake's
    own merge kept the default's case B); a block it does not name keeps the default's; a
    second --configfile and --config merge key by key, last."""
    import yaml
    from siloflow.configs import layered_config
    default = {"campaign": {"A": {"chi_f": [0.0]}, "B": {"chi_f": [1.0]}}, "run": {"seed": 1, "dt_fraction": 0.1},
               "seeds": [1]}
    out = layered_config(default, [{"campaign": {"A": {"chi_f": [0.5]}}, "run": {"dt_fraction": 0.05}},
                                   {"seeds": [2, 3], "run": {"seed": 4}}], {"run": {"chunk_steps": 100}})
    assert out == {"campaign": {"A": {"chi_f": [0.5]}}, "run": {"dt_fraction": 0.05, "seed": 4, "chunk_steps": 100},
                   "seeds": [2, 3]}
    assert default["campaign"]["B"] == {"chi_f": [1.0]}                       # the default is not changed
    work = copy_checkout(tmp_path)
    only_a = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    del only_a["campaign"]["B"]
    (work / "only_a.yaml").write_text(yaml.safe_dump(only_a))
    jobs = planned_jobs(work, "results/constants/constants.json", "--configfile", "only_a.yaml")
    n_a = len(only_a["campaign"]["A"]["chi_f"]) * len(only_a["campaign"]["A"]["orifice_radius"])
    assert jobs["simulate"] == n_a and jobs["aggregate"] == 1, jobs


def test_the_configfile_list_is_where_the_layering_reads_it(tmp_path):
    """The Snakefile layers configs on the --configfile list it reads at
    workflow.config_settings.configfiles, which Snakemake offers as no public API: on the
    pinned Snakemake (environment-pip.txt) it holds the command line's files, absolute and in
    their order, and not the workflow's own configfile:.  Fails if it goes or means otherwise."""
    pins = [ln for ln in (ROOT / "environment-pip.txt").read_text().splitlines() if ln.startswith("snakemake==")]
    assert len(pins) == 1, "environment-pip.txt must pin snakemake: the config layering reads a private attribute"
    for name in ("default", "one", "two"):
        (tmp_path / f"{name}.yaml").write_text(f"{name}: 1\n")
    (tmp_path / "Snakefile").write_text(
        'configfile: "default.yaml"\n'
        'print("configfiles:", [str(p) for p in workflow.config_settings.configfiles])\n'
        'rule all:\n    input: []\n')
    res = snakemake("-n", "--cores", "1", "--configfile", "two.yaml", "one.yaml", cwd=tmp_path, timeout=300)
    out = res.stdout + res.stderr
    assert res.returncode == 0, "workflow.config_settings.configfiles, read by the Snakefile, failed:\n" + out[-3000:]
    seen = [ln for ln in res.stdout.splitlines() if ln.startswith("configfiles:")]
    assert seen == [f"configfiles: {[str(tmp_path / 'two.yaml'), str(tmp_path / 'one.yaml')]}"], out[-3000:]


def test_broken_study_configs_fail_their_own_targets_only(tmp_path):
    """With both study configs unusable (an unknown key), the default target is planned as
    before; each study's own target fails with the file and the offending key named."""
    work = copy_checkout(tmp_path)
    (work / "broken.yaml").write_text("seeds: [1]\ncolour: red\n")
    broken = ("--config", "sensitivity_config=broken.yaml", "paper_points_config=broken.yaml")
    jobs = planned_jobs(work, *broken)
    assert jobs["simulate"] >= 1 and not {"sensitivity_run", "paper_points_run"} & set(jobs), jobs
    for study, name in (("sensitivity", "sensitivity study"), ("paper_points", "paper points")):
        res = snakemake("-n", "--cores", "1", study, *broken, cwd=work, timeout=300)
        assert res.returncode != 0
        out = res.stdout + res.stderr
        assert f"the {name} config broken.yaml cannot be used" in out and "colour" in out, out[-3000:]


def test_default_campaign_covers_the_papers_sweep():
    """config/config.yaml: both cases, the paper's five chi_f each, R' = R / r_e spanning at
    least 4 to 12, and every run a valid silodem spec."""
    import yaml
    from siloflow.campaign import run_spec, run_table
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
    res = snakemake("-n", "--cores", "1", "--configfile", str(bad), timeout=300)
    assert res.returncode != 0
    assert "colour" in res.stdout + res.stderr


def test_renamed_engine_key_is_named(tmp_path):
    """engine.dt_fraction (it only ever set the contact-property impacts' time step) fails the
    workflow naming its new name, engine.impact_dt_fraction."""
    bad = tmp_path / "old.yaml"
    bad.write_text((ROOT / "config/ci.yaml").read_text().replace("impact_dt_fraction:", "dt_fraction:"))
    res = snakemake("-n", "--cores", "1", "--configfile", str(bad), timeout=300)
    assert res.returncode != 0
    assert "'engine.dt_fraction' was renamed 'engine.impact_dt_fraction'" in res.stdout + res.stderr


def test_checker_fails_on_a_wrong_constant():
    """The constants checker names the constant, its value and its band when out of band,
    and checks the qualitative claims (W rising with chi_f)."""
    import pandas as pd
    constants = {"phi_inf": {"value": 0.9, "error": 0.01, "published": 0.638}, "alpha": {"value": 8.0, "error": 1.0}}
    per_run = pd.DataFrame({"case": ["A"] * 2, "R": [0.01] * 2, "chi_f": [0.0, 1.0],
                            "W": [0.05, 0.03], "W_err": [0.001, 0.001]})
    lines = check_lines(constants, per_run, {}, {"phi_inf": [0.3, 0.75], "alpha": [3, 14], "nu": [1, 10]},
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
    claims = {"w_increases_with_chi_f": True, "fine_fraction_max_pull": 4.0, "fine_fraction_cases": ["A"]}
    empty = pd.DataFrame(columns=["case", "R", "chi_f", "W", "W_err"])
    lines = check_lines({}, empty, {}, {}, claims)
    assert len(lines) == 2 and all(ln.startswith("FAIL") for ln in lines), lines
    assert "not checked" in lines[0] and "no annulus" in lines[1] and "case(s) A" in lines[1]
    one_chi = pd.DataFrame({"case": ["A", "A"], "R": [0.01, 0.02], "chi_f": [0.5, 0.5],
                            "W": [0.05, 0.1], "W_err": [0.001, 0.001]})
    nan_w = pd.DataFrame({"case": ["A"] * 2, "R": [0.01] * 2, "chi_f": [0.0, 1.0],
                          "W": [0.05, float("nan")], "W_err": [0.001, float("nan")]})
    for per_run in (one_chi, nan_w):
        (line,) = check_lines({}, per_run, {}, {}, {"w_increases_with_chi_f": True})
        assert line.startswith("FAIL W increases with chi_f: not checked"), line
    sparse = _fine_fraction_dataset([], n=19)          # below the 20 crossings an annulus needs
    (line,) = check_lines({}, empty, {"A": sparse}, {}, {"fine_fraction_max_pull": 4.0})
    assert line.startswith("FAIL fine fraction") and "no annulus" in line, line


def _run_checker(tmp_path, constants, bands):
    """workflow/scripts/check_constants.py run in this process with the snakemake object it
    gets from Snakemake; returns the SystemExit it raised (None if it ended normally)."""
    import json
    import runpy
    import types

    import pandas as pd
    from silodem.provenance import write_csv_atomic
    (tmp_path / "constants.json").write_text(json.dumps({"constants": constants}))
    write_csv_atomic(pd.DataFrame(columns=["case", "R", "chi_f", "W", "W_err"]), tmp_path / "per_run.csv")

    class Params(dict):
        __getattr__ = dict.__getitem__
    ns = types.SimpleNamespace
    job = ns(input=ns(constants=str(tmp_path / "constants.json"), per_run=str(tmp_path / "per_run.csv"),
                      datasets=[], reference=[], seed_scatter=[]),
             params=Params(bands=bands, claims={}, band_sd=None), log=[str(tmp_path / "check.log")],
             output=ns(report=str(tmp_path / "check.txt")))
    try:
        runpy.run_path(str(ROOT / "workflow/scripts/check_constants.py"), init_globals={"snakemake": job})
    except SystemExit as exc:
        return exc
    return None


def test_w_step_check_counts_the_seed_scatter():
    """W falling by 1 % between two chi_f with block errors of 0.2 % is a 3.5 sigma drop, a FAIL
    on block errors alone; with a seed scatter of 2 % (one seed's W) it is -0.35 sigma, a PASS;
    and the claim of velocity collapse holds each case to its own limit."""
    import pandas as pd
    from siloflow.checks import velocity_profiles_collapse, w_increases_with_chi_f
    per_run = pd.DataFrame({"case": ["B", "B"], "R": [0.075] * 2, "chi_f": [0.0, 0.02], "seed": [1, 1],
                            "W": [40.0, 39.6], "W_err": [0.08, 0.08]})
    strict = w_increases_with_chi_f(per_run)
    assert not strict.passed and "smallest step -3.54 sigma" in strict.line()
    loose = w_increases_with_chi_f(per_run, seed_scatter=0.02)
    assert loose.passed and "smallest step -0.35 sigma" in loose.line() and "seed scatter of 2.0 %" in loose.line()
    spreads = {"velocity_spread_A": {"quantity": "velocity_spread", "case": "A", "value": 0.04},
               "velocity_spread_B": {"quantity": "velocity_spread", "case": "B", "value": 0.10}}
    assert velocity_profiles_collapse(spreads, {"A": 0.05, "B": 0.12}).passed
    assert not velocity_profiles_collapse(spreads, {"A": 0.03, "B": 0.12}).passed
    assert not velocity_profiles_collapse(spreads, 0.05).passed
    assert not velocity_profiles_collapse({}, {"A": 0.05}).passed


def test_checker_script_exits_non_zero_naming_the_constant(tmp_path):
    """The workflow's check job on a wrong constants file exits non-zero, names the failing
    constant with its value and band, and writes no report; on a good one it ends normally
    and the report holds a PASS per constant."""
    bands = {"phi_inf": [0.3, 0.75], "alpha": [3, 14]}
    bad = _run_checker(tmp_path, {"phi_inf": {"value": 0.9, "error": 0.01}, "alpha": {"value": 8.0, "error": 1.0}},
                       bands)
    assert bad is not None and bad.code != 0
    assert "FAIL phi_inf = 0.9 +- 0.01, band [0.3, 0.75]" in str(bad.code) and "alpha" not in str(bad.code)
    assert not (tmp_path / "check.txt").exists()
    good = _run_checker(tmp_path, {"phi_inf": {"value": 0.6, "error": 0.01}, "alpha": {"value": 8.0, "error": 1.0}},
                        bands)
    assert good is None
    assert (tmp_path / "check.txt").read_text().count("PASS") == 2


# ---------------------------------------------------------------- the CI campaign (end-to-end tier)
def _stamps(paths):
    return {p: p.stat().st_mtime_ns for p in paths}


@pytest.mark.slow
def test_ci_campaign_passes_its_check(ci_campaign):
    """The CI campaign on a fresh copy: every rule ran (Snakemake checks the outputs), the
    constants check against the seed reference passes (the claims and the reference's 28
    checks), the paper points' comparison holds both cases' W ratio, and the reproduction
    table's Markdown is its CSV's, with a verdict on every claim the campaign measures."""
    import pandas as pd
    from siloflow.reproduction import markdown_table, read_frame
    check = (ci_campaign / "results/constants/check.txt").read_text()
    assert "FAIL" not in check and check.count("PASS") >= 3 + 28
    assert "PASS mean W / reference - 1 over the 15 runs of all cases" in check
    comparison = pd.read_csv(ci_campaign / "results/constants/paper_points.csv", comment="#")
    assert {"W_over_eq8", "W_ratio_fine_over_coarse"} <= set(comparison.quantity)
    frame = read_frame(ci_campaign / "results/reproduction.csv")
    text = (ci_campaign / "results/reproduction.md").read_text()
    assert text.split("-->\n")[-1] == markdown_table(frame)
    measured = frame[frame.campaign != "-"]
    assert len(measured) >= 12
    assert measured.verdict.str.contains("campaign: (?:agrees|differs|not resolved)").all()


@pytest.mark.slow
def test_ci_campaign_figures_show_its_own_numbers(ci_campaign, tmp_path):
    """Fig. 7's and Fig. 8's points are the campaign's own Omega phi_c and scaled flow rates
    (drawn again from its results/constants files and read back)."""
    import math
    from conftest import panel, same_points
    from siloflow import figures
    from siloflow.io import read_constants, read_table
    per_run = read_table(ci_campaign / "results/constants/per_run.csv")
    constants = read_constants(ci_campaign / "results/constants/constants.json")
    assert len(per_run) == 15
    fig = figures.fig7(tmp_path / "fig7.pdf", per_run, constants)
    same_points(panel(fig, "(b) collapse"), per_run.R_prime, per_run.omega_phi_c)
    fig = figures.fig8(tmp_path / "fig8.pdf", per_run, constants)
    same_points(fig.axes[0], per_run.R / per_run.r_e, per_run.W / (per_run.rho * math.sqrt(9.81) * per_run.r_e**2.5))


@pytest.mark.slow
def test_refit_reruns_the_fits_and_what_follows_without_resimulating(ci_campaign):
    """'-R fit' rewrites the constants and the figures built from them; the fills and runs are
    not touched."""
    runs = sorted((ci_campaign / "results/runs").rglob("*.nc")) + sorted((ci_campaign / "results/fills").rglob("*"))
    before = _stamps(runs)
    constants = ci_campaign / "results/constants/constants.json"
    fig7 = ci_campaign / "results/figures/fig7.pdf"
    fitted, drawn = constants.stat().st_mtime_ns, fig7.stat().st_mtime_ns
    res = snakemake("--cores", "2", "--configfile", "config/ci.yaml", "-R", "fit", cwd=ci_campaign, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _stamps(runs) == before
    assert constants.stat().st_mtime_ns > fitted and fig7.stat().st_mtime_ns > drawn


@pytest.mark.slow
def test_a_deleted_figure_is_rebuilt_alone(ci_campaign):
    """A deleted figure file is made again by the same command, and nothing else is: every
    other output (logs apart) keeps its modification time."""
    results = ci_campaign / "results"
    fig7 = results / "figures/fig7.pdf"
    fig7.unlink()
    others = [p for p in results.rglob("*") if p.is_file() and p.relative_to(results).parts[0] != "logs"
              and p.name != "fig7.png"]
    before = _stamps(others)
    res = snakemake("--cores", "2", "--configfile", "config/ci.yaml", cwd=ci_campaign, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert fig7.is_file() and _stamps(others) == before


@pytest.mark.slow
def test_report_and_effective_size_build_from_the_same_runs(ci_campaign):
    """The HTML report holds the figures, the constants and the captions with our numbers; the
    effective-size comparison (part of the main job, and its own target) compares every
    definition over the 15 runs without resimulating."""
    import numpy as np
    import pandas as pd
    runs = sorted((ci_campaign / "results/runs").rglob("*.nc"))
    before = _stamps(runs)
    res = snakemake("--configfile", "config/ci.yaml", "--report", "report.html", cwd=ci_campaign, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    report = (ci_campaign / "report.html").read_text(errors="replace")
    for name in ("fig2", "fig7", "fig8", "constants"):
        assert name in report, name
    # the captions with rows of the reproduction table carry them (siloflow.captions)
    assert report.count("Our numbers beside the paper") == 8
    res = snakemake("effective_size", "--cores", "2", "--configfile", "config/ci.yaml", cwd=ci_campaign, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    table = pd.read_csv(ci_campaign / "results/effective_size/effective_size.csv", comment="#")
    assert len(table) == 10 and (table.n_runs == 15).all() and np.isfinite(table.rms).all()
    assert _stamps(runs) == before


#: 0.8 g for case B: rigid grains' W scales as sqrt(g) (dimensional analysis), so every W of
#: case B falls by 1 - sqrt(0.8) = 10.6 %, where the reference's band for case B's mean W is
#: +-5.8 % (reference/ci_seeds/README.md)
LOW_GRAVITY = 0.8 * 9.81


@pytest.mark.slow
def test_case_b_with_less_gravity_fails_the_check_naming_case_b(ci_campaign, tmp_path):
    """The check can fail: the CI campaign with case B's gravity lowered to 0.8 g (its W
    -10.6 %, the physics of a code bug of that size) reruns case B's fills and runs alone (case
    A's files are the shared campaign's) and fails check_constants, naming case B's mean flow
    rate, while case A's mean passes; no check report is left."""
    import shutil
    import xarray as xr
    import yaml
    work = tmp_path / "wf"
    shutil.copytree(ci_campaign, work, symlinks=True)
    (work / "config/low_gravity_B.yaml").write_text(f"campaign: {{B: {{run: {{gravity: {LOW_GRAVITY}}}}}}}\n")
    case_a = sorted((work / "results/runs/A").glob("*.nc")) + sorted((work / "results/fills/A").glob("*.fill"))
    before = _stamps(case_a)
    res = snakemake("--cores", "2", "--configfile", "config/ci.yaml", "config/low_gravity_B.yaml", "--",
                    "results/constants/check.txt", cwd=work)
    assert res.returncode != 0
    assert _stamps(case_a) == before
    runs_b = sorted((work / "results/runs/B").glob("*.nc"))
    assert len(runs_b) == 6
    for path in runs_b:                                  # the overlay reached case B's runs
        with xr.open_dataset(path) as run:
            assert yaml.safe_load(run.attrs["spec_yaml"])["gravity"] == LOW_GRAVITY
    lines = (work / "results/logs/check_constants.log").read_text().splitlines()
    ratio = {ln.split(" over the ")[1].split(" runs of ")[1].split(" = ")[0]: ln for ln in lines
             if "mean W / reference - 1 over the" in ln}
    assert ratio["case B"].startswith("FAIL") and ratio["case A"].startswith("PASS"), lines
    shift = float(ratio["case B"].split(" = ")[1].split(" %")[0]) / 100
    assert -0.16 < shift < -0.06, ratio["case B"]        # -10.6 % expected, within the seed scatter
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
    claims = {"fine_fraction_max_pull": 4.0, "fine_fraction_cases": ["A"]}
    empty = pd.DataFrame(columns=["case", "R", "chi_f", "W", "W_err"])
    rim = check_lines({}, empty, {"A": _fine_fraction_dataset([7, 8])}, {}, claims)
    assert rim[0].startswith("PASS fine fraction") and "A rim 13.4" in rim[0], rim
    inner = check_lines({}, empty, {"A": _fine_fraction_dataset([3])}, {}, claims)
    assert inner[0].startswith("FAIL fine fraction") and "13.42 sigma" in inner[0], inner
    other = check_lines({}, empty, {"A": _fine_fraction_dataset([]),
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
    from siloflow.campaign import path_number, run_table
    config = {"campaign": {"A": {"chi_f": [0.5, 0.50000001], "orifice_radius": [0.0123456, 0.01234561]}},
              "seeds": [1]}
    table = run_table(config)
    assert len({(r["chi"], r["R"]) for r in table}) == 4
    assert {float(r["R"]) for r in table} == {0.0123456, 0.01234561}
    assert path_number(1.0) == "1" and path_number(0.0875) == "0.0875" and path_number(1e-5) == "1e-05"
    for name in ("config", "ci", "paper"):
        for case in yaml.safe_load((ROOT / f"config/{name}.yaml").read_text())["campaign"].values():
            assert all(path_number(x) == f"{x:g}" for x in case["chi_f"] + case["orifice_radius"])


@pytest.mark.slow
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


@pytest.mark.slow
def test_killed_campaign_resumes_without_rerunning_finished_runs(tmp_path):
    """The workflow killed with SIGKILL (its whole process group) while the second of two
    runs is past its first checkpoint (one at every 1000-step chunk boundary): after 'snakemake
    --unlock' the same command neither refills nor reruns the finished run, and the killed
    one resumes from its checkpoint."""
    import os
    import signal
    import time
    import yaml
    work = copy_checkout(tmp_path)
    config = yaml.safe_load((work / "config/ci.yaml").read_text())
    config["campaign"]["A"] = {"silo_radius": 0.012, "fill_height": 0.015, "chi_f": [1.0],
                               "orifice_radius": [0.0045, 0.005]}
    config["run"] = {"discharge": {"transient_time": 0.02, "steady_crossings": 150, "max_time": 1.0},
                     "chunk_steps": 1000, "checkpoint": {"interval_wall_s": 1e-9}}
    (work / "tiny.yaml").write_text(yaml.safe_dump(config))
    runs = [work / f"results/runs/A/chi1_R{R}_s1.nc" for R in ("0.0045", "0.005")]
    args = ["snakemake", *[str(p.relative_to(work)) for p in runs], "--cores", "1", "--configfile", "tiny.yaml"]
    with open(tmp_path / "first.log", "w") as out:
        proc = subprocess.Popen(args, cwd=work, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)

    def second_started():
        done = [p for p in runs if p.exists()]
        return len(done) == 1 and any(p.with_name(p.name + ".checkpoint").exists() for p in runs if p not in done)
    deadline = time.monotonic() + 600          # a guard against a hung test, not a measurement
    while not second_started():
        assert proc.poll() is None, (tmp_path / "first.log").read_text()
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done = next(p for p in runs if p.exists())
    killed = next(p for p in runs if p is not done)
    stamps = {p: p.stat().st_mtime_ns for p in [done, work / "results/fills/A/chi1_s1.fill"]}
    assert snakemake("--unlock", "--cores", "1", "--configfile", "tiny.yaml", cwd=work).returncode == 0
    res = subprocess.run(args, cwd=work, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert killed.exists() and {p: p.stat().st_mtime_ns for p in stamps} == stamps
    log = work / f"results/logs/simulate/A_chi1_R{killed.name.split('_R')[1].split('_s')[0]}_s1.log"
    assert "resuming from" in log.read_text()
