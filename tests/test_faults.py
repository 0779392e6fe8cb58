"""Faults a user meets: every bad input or file ends in one line 'silodem: error: ...' and an
exit code, never a traceback; output paths and memory are checked before any work; output
files respect the umask."""
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml

from silodem import preflight, runner
from silodem.checkpoint import write_atomic
from silodem.spec import load_spec

TINY = {"case": "A", "chi_f": 0.5, "n_particles": 600, "orifice_radius": 5.0e-3, "silo_radius": 12.0e-3,
        "discharge": {"steady_crossings": 100, "transient_mass_fraction": 0.05}, "seed": 5,
        "checkpoint": {"interval_wall_s": 0.3}}


def cli(*args, **kw):
    """Run the CLI in a subprocess; returns the CompletedProcess (text)."""
    return subprocess.run([sys.executable, "-m", "silodem.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=600, **kw)


def one_line_error(res, code=2):
    """The process failed with ``code`` and printed one 'silodem: error:' line, no traceback."""
    assert res.returncode == code, res.stderr
    assert "Traceback" not in res.stderr, res.stderr
    errors = [ln for ln in res.stderr.splitlines() if not ln.startswith("warning:")]
    assert len(errors) == 1 and errors[0].startswith("silodem: "), res.stderr
    return errors[0]


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "tiny.yaml"
    path.write_text(yaml.safe_dump(TINY))
    return path


@pytest.fixture(scope="module")
def fill_file(spec_file):
    path = spec_file.with_name("tiny.fill")
    subprocess.run([sys.executable, "-m", "silodem.cli", "fill", spec_file, "--out", path, "--quiet"], check=True)
    return path


@pytest.fixture(scope="module")
def run_file(spec_file, fill_file):
    path = spec_file.with_name("tiny.nc")
    subprocess.run([sys.executable, "-m", "silodem.cli", "run", spec_file, "--out", path, "--fill", fill_file,
                    "--quiet", "--set", "discharge.steady_crossings=20"], check=True)
    return path


# ---------------------------------------------------------------- output paths, before any work
def test_output_paths_are_checked_before_any_work(spec_file, tmp_path):
    """An existing directory as --out, a folder below a regular file, a checkpoint path or
    snapshot folder that cannot be made: refused at once (no fill is made), naming the path."""
    (tmp_path / "adir").mkdir()
    (tmp_path / "afile").write_text("")
    (tmp_path / "r.nc.checkpoint").mkdir()
    (tmp_path / "s.nc.snapshots").write_text("")
    cases = [
        (("run", spec_file, "--out", tmp_path / "adir"), "run file .*adir is an existing directory"),
        (("fill", spec_file, "--out", tmp_path / "adir"), "fill file .*adir is an existing directory"),
        (("run", spec_file, "--out", tmp_path / "afile" / "x.nc"), "cannot write the run file .*afile/x.nc"),
        (("run", spec_file, "--out", tmp_path / "r.nc"), "checkpoint .*r.nc.checkpoint is an existing directory"),
        (("run", spec_file, "--out", tmp_path / "s.nc", "--set", "output.snapshot_interval=0.01"),
         "cannot write the snapshot .*s.nc.snapshots/frame00000.xyz"),
        (("snapshot", spec_file, "--out", tmp_path / "adir"), "snapshot .*adir is an existing directory"),
    ]
    import re
    for args, pattern in cases:
        start = time.monotonic()
        res = cli(*args, "--quiet") if args[0] != "snapshot" else cli(*args)
        line = one_line_error(res)
        assert re.search(pattern, line), (args, line)
        assert time.monotonic() - start < 20, "the check came after the work"
    assert not (tmp_path / "r.nc").exists() and not (tmp_path / "s.nc").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders; covered by the tmpfs test")
def test_read_only_folder_is_refused_before_any_work(spec_file, tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        line = one_line_error(cli("run", spec_file, "--out", folder / "x.nc", "--quiet"))
        assert "cannot write the run file" in line and "Permission denied" in line
    finally:
        folder.chmod(0o700)


def test_read_only_file_system_is_refused_before_any_work(spec_file, tmp_path):
    """A read-only mount (as root: a tmpfs mounted ro) is found before any work."""
    mnt = tmpfs(tmp_path / "ro", "1m", "ro")
    try:
        line = one_line_error(cli("fill", spec_file, "--out", mnt / "sub" / "x.fill", "--quiet"))
        assert "cannot write the fill file" in line and "Read-only file system" in line
    finally:
        subprocess.run(["umount", mnt], check=False)


def tmpfs(path, size, *options):
    """Mount a tmpfs of ``size`` at ``path`` (root only); skip where that is impossible,
    except under CI (CI=true), where it fails."""
    path.mkdir(parents=True, exist_ok=True)
    reason = None
    if os.geteuid() != 0:
        reason = "mounting a tmpfs needs root"
    else:
        res = subprocess.run(["mount", "-t", "tmpfs", "-o", ",".join([f"size={size}", *options]), "tmpfs", path],
                             capture_output=True, text=True)
        if res.returncode:
            reason = f"mount -t tmpfs failed: {res.stderr.strip()}"
    if reason:
        if os.environ.get("CI"):
            pytest.fail(reason + " (CI is set: this test must run)")
        pytest.skip(reason)
    return path


# ---------------------------------------------------------------- memory
def test_too_many_grains_are_refused_naming_the_estimate(spec_file, tmp_path, monkeypatch):
    """n_particles: 1e9 (about 670 GB of engine state) is refused before any allocation,
    naming the estimate and the memory available; a small run refused when memory is short."""
    line = one_line_error(cli("run", spec_file, "--out", tmp_path / "x.nc", "--set", "n_particles=1e9"))
    assert "'n_particles' = 1000000000 needs about 2,79" in line and "GiB of memory available" in line
    monkeypatch.setattr(preflight, "available_memory", lambda: 200 * 2**20)
    with pytest.raises(preflight.PreflightError, match=r"'n_particles' = 600 needs about 0.3 GiB .* more than "
                                                        r"the 0.2 GiB of memory available"):
        runner.fill(load_spec(TINY), tmp_path / "x.fill")


# ---------------------------------------------------------------- bad files and YAML
def test_bad_yaml_and_files_end_in_one_line(spec_file, fill_file, run_file, tmp_path):
    """YAML syntax errors (file: named with its line; --set), Python tags, duplicate keys, a
    truncated or foreign checkpoint, 'info' on a fill, a text file or a truncated run file,
    'snapshot' and '--fill' given a file of the wrong kind: one line each, exit code 2."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("case: A\nchi_f: [0.5\nn_particles: 10\n")
    assert f"run spec {bad} line 3" in one_line_error(cli("run", bad, "--out", tmp_path / "x.nc"))
    line = one_line_error(cli("run", spec_file, "--out", tmp_path / "x.nc", "--set", "chi_f=[0.5"))
    assert "override 'chi_f=[0.5' line 1" in line
    bad.write_text("case: !!python/object/apply:os.system ['echo hacked']\n")
    assert "line 1, column 7: could not determine a constructor" in one_line_error(cli("fill", bad, "--out", tmp_path / "x"))
    bad.write_text("chi_f: 0.5\nn_particles: 600\nchi_f: 0.6\n")
    assert "line 3, column 1: duplicate key 'chi_f'" in one_line_error(cli("fill", bad, "--out", tmp_path / "x"))

    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    ckpt.write_bytes(fill_file.read_bytes()[:5000])                       # truncated
    line = one_line_error(cli("run", spec_file, "--out", out, "--quiet"))
    assert "is not a usable silodem checkpoint file" in line and "delete it or start afresh with --fresh" in line
    ckpt.write_bytes(fill_file.read_bytes())                              # a fill, not a checkpoint
    assert "is a silodem fill file, not a checkpoint file" in one_line_error(cli("run", spec_file, "--out", out))
    ckpt.write_bytes(run_file.read_bytes())                               # a netCDF file
    assert "not a usable silodem checkpoint file" in one_line_error(cli("run", spec_file, "--out", out))

    assert "not a complete silodem run file" in one_line_error(cli("info", fill_file))
    assert "not a complete silodem run file" in one_line_error(cli("info", spec_file))
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(run_file.read_bytes()[:4000])
    assert "not a complete silodem run file" in one_line_error(cli("info", truncated))
    foreign = tmp_path / "foreign.nc"
    import xarray as xr
    xr.Dataset({"a": ("x", [1.0])}).to_netcdf(foreign)
    assert "is a netCDF file but not a silodem run file" in one_line_error(cli("info", foreign))
    assert "run file" in one_line_error(cli("info", tmp_path / "missing.nc"))

    assert "not a usable silodem fill file" in one_line_error(cli("snapshot", run_file, "--out", tmp_path / "a.xyz"))
    line = one_line_error(cli("run", spec_file, "--out", tmp_path / "y.nc", "--fill", run_file))
    assert "not a usable silodem fill file" in line and "make one for this spec with 'silodem fill'" in line
    line = one_line_error(cli("run", spec_file, "--out", tmp_path / "y.nc", "--fill", fill_file, "--set", "chi_f=0.4"))
    assert "different run spec; make one for this spec with 'silodem fill'" in line and "--fresh" not in line


def test_version_help_and_info(run_file):
    """--version; --help names the automatic resume and the exit codes; 'info' on a run."""
    res = cli("--version")
    assert res.returncode == 0 and res.stdout.startswith("silodem 0.")
    text = cli("run", "--help").stdout
    assert "OUT.checkpoint" in text and "resumes" in text and "exit codes" in text and "130" in text
    assert "W = " in cli("info", run_file).stdout


# ---------------------------------------------------------------- umask
@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_output_files_respect_the_umask(tmp_path, mask, mode):
    """Run files, fills, checkpoints, snapshots and tables are created 0666 & ~umask (they
    were 0600 whatever the umask, unreadable by colleagues on a shared file system)."""
    from silodem.provenance import write_csv_atomic
    import pandas as pd
    old = os.umask(mask)
    try:
        write_atomic(tmp_path / "a.bin", lambda tmp: open(tmp, "w").close())
        write_csv_atomic(pd.DataFrame({"a": [1]}), tmp_path / "t.csv")
    finally:
        os.umask(old)
    for name in ("a.bin", "t.csv"):
        assert (tmp_path / name).stat().st_mode & 0o777 == mode, name


def test_cli_outputs_respect_the_umask(spec_file, fill_file, run_file, tmp_path):
    """The CLI's fill, run and snapshot files under umask 022 are readable by others."""
    xyz = tmp_path / "f.xyz"
    res = cli("snapshot", fill_file, "--out", xyz, preexec_fn=lambda: os.umask(0o022))
    assert res.returncode == 0, res.stderr
    for path in (fill_file, run_file, xyz):          # the fixtures ran under the test's umask 022
        assert path.stat().st_mode & 0o777 == 0o644, path


# ---------------------------------------------------------------- Ctrl-C
def test_ctrl_c_stops_cleanly_and_says_how_to_resume(spec_file, tmp_path):
    """SIGINT during the discharge: exit code 130, one line naming the kept checkpoint and
    how to resume (no numba or Python traceback); the same command resumes."""
    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    proc = subprocess.Popen([sys.executable, "-m", "silodem.cli", "run", spec_file, "--out", out, "--quiet"],
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not ckpt.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    res = subprocess.CompletedProcess(proc.args, proc.returncode, "", err)
    line = one_line_error(res, code=130)
    assert line.startswith("silodem: interrupted: the last checkpoint") and "run the same command again" in line
    assert ckpt.exists() and not out.exists()
    res = cli("run", spec_file, "--out", out)
    assert res.returncode == 0 and "resuming from" in res.stderr
