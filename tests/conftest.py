"""The suite's two tiers and the helpers its modules share (tests/README.md).

``python -m pytest`` runs the fast tier; ``python -m pytest --runslow`` adds the end-to-end
tier, the tests marked ``slow`` (campaigns through Snakemake, fault injection with real
processes, the SLURM cluster); ``-m slow`` with it runs that tier alone.
"""
from __future__ import annotations

import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

if os.environ.get("PYTEST_XDIST_WORKER"):
    # The fast tier runs in two processes (pytest-xdist, below), one core each: the engine's
    # kernels use one thread unless a test asks for more, and OpenMP threads sleep while they
    # wait for work instead of spinning on the core the other process needs.  Both compile into
    # the one kernel cache, which the end-to-end tier then finds warm (silodem._jit).
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    import silodem           # first: it chooses numba's threading layer before the pool starts
    silodem.set_threads(1)

#: The smallest run of the engine that still fills, discharges with reinsertion and writes a
#: run file: 600 grains of case A, 100 steady crossings (no periodic checkpoint: the default
#: interval is longer than the run).
TINY = {"case": "A", "chi_f": 0.5, "n_particles": 600, "orifice_radius": 5.0e-3, "silo_radius": 12.0e-3,
        "discharge": {"steady_crossings": 100, "transient_mass_fraction": 0.05}, "seed": 5}
#: TINY with a checkpoint after every chunk of 1000 steps (an interval shorter than any
#: chunk), so that the resumption tests count checkpoints, not seconds.
CHECKPOINTED = {**TINY, "chunk_steps": 1000, "checkpoint": {"interval_wall_s": 1e-9}}


# ---------------------------------------------------------------- tiers
def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False,
                     help="also run the end-to-end tier (tests marked slow)")


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_auto_num_workers(config):
    """Test processes for ``-n auto`` (pyproject addopts): two for the fast tier (on a 2-core
    machine its tests then share the cores: analysis, figures and Snakemake's planning are
    single-threaded); none, so one process, with --runslow, whose campaigns use every core
    themselves and share one CI campaign, built once per test run."""
    return 0 if config.getoption("--runslow") else min(2, os.cpu_count() or 1)


def pytest_collection_modifyitems(config, items):
    """A test marked slurm is also slow; slow tests are skipped without --runslow."""
    for item in items:
        if item.get_closest_marker("slurm"):
            item.add_marker(pytest.mark.slow)
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="end-to-end tier: run with --runslow")
    for item in items:
        if item.get_closest_marker("slow"):
            item.add_marker(skip)


def in_ci() -> bool:
    """CI is set (as .ci/run's caller sets it): a test that would skip for want of a tool fails."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def skip_or_fail(reason: str):
    """Skip with ``reason``; under CI fail instead, so that CI cannot pass without the test."""
    if in_ci():
        pytest.fail(reason + " (CI is set: this test must run)", pytrace=False)
    pytest.skip(reason)


# ---------------------------------------------------------------- the command-line tools
def silodem_process(*args, **kw) -> subprocess.CompletedProcess:
    """``python -m silodem.cli ARGS`` in a subprocess (text output captured)."""
    return subprocess.run([sys.executable, "-m", "silodem.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=600, **kw)


def silodem_popen(*args, **kw) -> subprocess.Popen:
    """``python -m silodem.cli ARGS`` started in the background, its stderr piped (text)."""
    return subprocess.Popen([sys.executable, "-m", "silodem.cli", *map(str, args)], stderr=subprocess.PIPE,
                            text=True, **kw)


def one_line_error(code: int, stderr: str, expected_code: int = 2) -> str:
    """The command ended with ``expected_code`` and printed exactly one 'silodem: ...' line
    (besides warnings and progress lines), no traceback; returns that line."""
    assert code == expected_code, stderr
    lines = stderr.splitlines()
    errors = [ln for ln in lines if ln.startswith("silodem: ")]
    other = [ln for ln in lines if not re.match(r"silodem: |warning: |\d\d:\d\d:\d\d |resuming from ", ln)]
    assert len(errors) == 1 and not other, stderr
    return errors[0]


@pytest.fixture
def silodem_main(capsys):
    """silodem_main(*args) -> (exit code, stdout, stderr) of the CLI's main() in this process."""
    from silodem.cli import main

    def call(*args):
        code = main([str(a) for a in args])
        out = capsys.readouterr()
        return code, out.out, out.err
    return call


# ---------------------------------------------------------------- run files and fills
def comparable(path):
    """The run file at ``path``, loaded, without its timing attributes (silodem.output.TIMING_ATTRS)."""
    import xarray as xr
    from silodem.output import TIMING_ATTRS
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    for key in TIMING_ATTRS:
        ds.attrs.pop(key, None)
    return ds


def _spec_file(tmp_path_factory, name, spec) -> pathlib.Path:
    import yaml
    path = tmp_path_factory.mktemp(name) / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


@pytest.fixture(scope="session")
def tiny_spec_file(tmp_path_factory) -> pathlib.Path:
    """TINY as a spec file."""
    return _spec_file(tmp_path_factory, "tiny", TINY)


@pytest.fixture(scope="session")
def tiny_fill_file(tiny_spec_file) -> pathlib.Path:
    """The settled fill of TINY, saved by runner.fill (as 'silodem fill' saves it)."""
    from silodem import runner
    from silodem.spec import load_spec
    path = tiny_spec_file.with_name("tiny.fill")
    runner.fill(load_spec(tiny_spec_file), path)
    return path


@pytest.fixture(scope="session")
def tiny_run_file(tiny_spec_file) -> pathlib.Path:
    """The uninterrupted run of TINY (its own fill), written by runner.run."""
    from silodem import runner
    from silodem.spec import load_spec
    path = tiny_spec_file.with_name("tiny.nc")
    runner.run(load_spec(tiny_spec_file), path)
    return path


@pytest.fixture(scope="session")
def tiny_reference(tiny_run_file):
    """The uninterrupted run of TINY as comparable() loads it."""
    return comparable(tiny_run_file)


@pytest.fixture(scope="session")
def checkpointed_spec_file(tmp_path_factory) -> pathlib.Path:
    """CHECKPOINTED as a spec file."""
    return _spec_file(tmp_path_factory, "checkpointed", CHECKPOINTED)


@pytest.fixture(scope="session")
def checkpointed_reference(checkpointed_spec_file):
    """The uninterrupted run of CHECKPOINTED (its own fill) as comparable() loads it."""
    from silodem import runner
    from silodem.spec import load_spec
    path = checkpointed_spec_file.with_name("checkpointed.nc")
    runner.run(load_spec(checkpointed_spec_file), path)
    return comparable(path)


def assert_same_fill(a, b):
    """Two Fill objects hold the same settled grains, bit for bit (their wall times apart)."""
    import numpy as np
    for name in ("positions", "velocities", "angular_velocities", "radii"):
        np.testing.assert_array_equal(getattr(a.system, name), getattr(b.system, name), err_msg=name)
    np.testing.assert_array_equal(a.species, b.species)
    assert (a.settle_time, a.height, a.bulk_volume_fraction) == (b.settle_time, b.height, b.bulk_volume_fraction)


# ---------------------------------------------------------------- figures read back
def plotted_points(ax):
    """All error-bar points drawn in the matplotlib axes ``ax`` as an (n, 2) array of (x, y),
    sorted by x then y."""
    import numpy as np
    from matplotlib.container import ErrorbarContainer
    series = [np.column_stack([np.asarray(v, float) for v in c.lines[0].get_data()])
              for c in ax.containers if isinstance(c, ErrorbarContainer)]
    xy = np.concatenate(series) if series else np.zeros((0, 2))
    return xy[np.lexsort((xy[:, 1], xy[:, 0]))]


def same_points(ax, x, y, rtol=1e-12):
    """The error-bar points drawn in ``ax`` are exactly {(x, y)} of the finite entries."""
    import numpy as np
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    want = np.column_stack([x[ok], y[ok]])
    want = want[np.lexsort((want[:, 1], want[:, 0]))]
    got = plotted_points(ax)
    assert got.shape == want.shape, (got.shape, want.shape)
    np.testing.assert_allclose(got, want, rtol=rtol)


def panel(fig, title_start):
    """The one axes of ``fig`` whose title starts with ``title_start``."""
    (ax,) = [a for a in fig.axes if a.get_title().startswith(title_start)]
    return ax


# ---------------------------------------------------------------- the workflow
def copy_checkout(tmp_path) -> pathlib.Path:
    """tmp_path / 'wf': the checkout without results, Snakemake's state, git or caches."""
    work = tmp_path / "wf"
    shutil.copytree(ROOT, work, ignore=shutil.ignore_patterns("results", ".snakemake", ".git", "__pycache__",
                                                              ".pytest_cache"))
    return work


def snakemake(*args, cwd=ROOT, timeout=1800, **kw) -> subprocess.CompletedProcess:
    """``snakemake ARGS`` in ``cwd`` (text output captured)."""
    return subprocess.run(["snakemake", *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, **kw)


def planned_jobs(work, *args) -> dict:
    """{rule: number of jobs} that ``snakemake --d3dag ARGS`` plans in ``work`` (the DAG as
    JSON, every job that is not yet done)."""
    import collections
    import json
    res = snakemake("--d3dag", "--cores", "2", *args, cwd=work, timeout=300)
    assert res.returncode == 0, res.stderr + res.stdout
    dag = json.loads(res.stdout[res.stdout.index("{"):])
    return dict(collections.Counter(node["value"]["rule"] for node in dag["nodes"]))


@pytest.fixture(scope="session")
def ci_campaign(tmp_path_factory):
    """A copy of the checkout in which ``snakemake --cores 2 --configfile config/ci.yaml`` has
    built every target (once per session, for every test that reads its outputs)."""
    work = copy_checkout(tmp_path_factory.mktemp("ci_campaign"))
    res = snakemake("--cores", "2", "--configfile", "config/ci.yaml", cwd=work)
    assert res.returncode == 0, res.stderr[-5000:]
    return work
