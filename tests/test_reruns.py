"""What a config change reruns, as Snakemake's own planner decides it.  In a copy of the
workflow whose CI campaign is recorded as made (``snakemake --touch`` records every fill's and
run's parameters, then the files are created, each run newer than its fill), Snakemake's plan
for a changed config (``snakemake --summary``) holds exactly the fills and runs whose result
depends on the change: a discharge rule reruns every run and no fill; a checkpoint interval, a
thread count or a job's resources nothing; a new smallest orifice its own runs alone; a
contact parameter of one case that case's fills and runs.  And what the fill and run rules
record (siloflow.tracking) and what reaches their scripts beside it."""
import copy
import csv
import io
import os
import pickle
import time

import pytest
import yaml

from conftest import ROOT, copy_checkout, snakemake

FILL = "results/fills/{case}/chi{chi}_s{seed}.fill"
RUN = "results/runs/{case}/chi{chi}_R{R}_s{seed}.nc"
BASE = yaml.safe_load((ROOT / "config/ci.yaml").read_text())


def files(config, case=None, R=None):
    """(fill paths, run paths) of the campaign ``config``, of one case and one R if given."""
    from siloflow.campaign import run_table
    rows = [r for r in run_table(config) if case in (None, r["case"]) and R in (None, float(r["R"]))]
    return {FILL.format(**r) for r in rows}, {RUN.format(**r) for r in rows}


def planned(work, config) -> dict:
    """{output: status} of every fill and run that Snakemake plans to make in ``work`` with
    ``config`` (a mapping, given as the --configfile): the rows of ``snakemake --summary
    simulations`` (its table of every output, with its status and plan) whose plan is not
    'no update'."""
    (work / "changed.yaml").write_text(yaml.safe_dump(config))
    res = snakemake("simulations", "--summary", "--cores", "1", "--configfile", "changed.yaml", cwd=work, timeout=300)
    assert res.returncode == 0, (res.stdout + res.stderr)[-3000:]
    rows = csv.DictReader(io.StringIO(res.stdout[res.stdout.index("output_file\t"):]), delimiter="\t")
    return {r["output_file"]: r["status"] for r in rows if r["plan"] != "no update"}


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A copy of the checkout in which every fill and run of config/ci.yaml is recorded as made
    with that config's parameters."""
    work = copy_checkout(tmp_path_factory.mktemp("reruns"))
    (work / "base.yaml").write_text(yaml.safe_dump(BASE))
    res = snakemake("simulations", "--touch", "--cores", "1", "--configfile", "base.yaml", cwd=work, timeout=300)
    assert res.returncode == 0, (res.stdout + res.stderr)[-3000:]
    fills, runs = files(BASE)
    made_at = time.time() - 100
    for path, stamp in [(p, made_at) for p in fills] + [(p, made_at + 10) for p in runs]:
        (work / path).parent.mkdir(parents=True, exist_ok=True)
        (work / path).touch()
        os.utime(work / path, (stamp, stamp))
    assert planned(work, BASE) == {}, "the recorded campaign is not up to date with its own config"
    return work


def changed(edit):
    config = copy.deepcopy(BASE)
    edit(config)
    return config


def test_a_discharge_rule_reruns_every_run_and_no_fill(made):
    jobs = planned(made, changed(lambda c: c["run"]["discharge"].update(steady_crossings=700)))
    assert set(jobs) == files(BASE)[1]
    assert set(jobs.values()) == {"params changed"}, jobs


def test_settings_that_move_no_result_rerun_nothing(made):
    """The checkpoint interval, the threads per simulation and the jobs' runtime and memory."""
    def edit(c):
        c["run"]["checkpoint"] = {"interval_wall_s": 7.5}
        c["threads_per_simulation"] = 2
        c["resources"] = {"simulate_runtime_min": 99, "simulate_mem_mb": 999}
    assert planned(made, changed(edit)) == {}


def test_a_new_smallest_orifice_plans_its_own_runs_alone(made):
    """Every fill is made with the case's smallest R, but does not depend on it (the silo
    radius is given): the runs at the new R start from the fills already made."""
    new = changed(lambda c: c["campaign"]["A"]["orifice_radius"].insert(0, 0.006))
    jobs = planned(made, new)
    assert set(jobs) == files(new, "A", 0.006)[1] and len(jobs) == len(BASE["campaign"]["A"]["chi_f"])
    assert set(jobs.values()) == {"missing"}, jobs


def test_a_contact_parameter_reruns_its_case_alone(made):
    jobs = planned(made, changed(lambda c: c["campaign"]["B"]["run"]["contact"].update(mu=0.4)))
    fills, runs = files(BASE, "B")
    assert set(jobs) == fills | runs
    assert set(jobs.values()) == {"params changed"}, jobs


def test_a_fill_depends_on_the_smallest_orifice_only_through_a_default_silo_radius():
    """With the silo radius given, the fill's recorded values are those of any R; without it
    R_S = 2.5 R of the smallest R, so a smaller R changes the fill."""
    from siloflow.tracking import fill_result_spec, run_result_spec
    spec = {"case": "A", "chi_f": 0.5, "fill_height": 0.03, "silo_radius": 0.018, "checkpoint": {"interval_wall_s": 60}}
    at = {R: {**spec, "orifice_radius": R} for R in (0.006, 0.0065)}
    assert fill_result_spec(at[0.006]) == fill_result_spec(at[0.0065])
    assert run_result_spec(at[0.006]) != run_result_spec(at[0.0065])
    assert "checkpoint" not in run_result_spec(at[0.006]) and "discharge" not in fill_result_spec(at[0.006])
    assert run_result_spec({**at[0.006], "checkpoint": {"interval_wall_s": 1}}) == run_result_spec(at[0.006])
    own = {R: {k: v for k, v in s.items() if k != "silo_radius"} for R, s in at.items()}
    assert fill_result_spec(own[0.006]) != fill_result_spec(own[0.0065])


def test_the_fill_records_what_its_digest_matches():
    """The fill's recorded values are the ones silodem matches a fill to its runs by."""
    import json
    from silodem.spec import load_spec
    from siloflow.tracking import fill_result_spec
    spec = {"case": "B", "chi_f": 0.16, "fill_height": 0.15, "silo_radius": 0.161, "orifice_radius": 0.05,
            "fill": {"dt_fraction": 0.04}}
    assert json.dumps(fill_result_spec(spec), sort_keys=True) == load_spec(spec).fill_digest()


def test_the_untracked_spec_reaches_the_script_as_the_spec():
    """A job's script loads its spec from the Untracked parameter as from the mapping, also
    after the pickling that carries parameters to a script."""
    from silodem.spec import load_spec
    from siloflow.tracking import Untracked
    spec = {"case": "A", "chi_f": 0.5, "fill_height": 0.03, "silo_radius": 0.018, "orifice_radius": 0.006,
            "discharge": {"steady_crossings": 10}}
    carried = pickle.loads(pickle.dumps(Untracked(spec)))
    assert load_spec(carried).values == load_spec(spec).values and dict(carried) == spec
