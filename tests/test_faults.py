"""Faults a user meets: every bad input or file ends in one line 'silodem: error: ...' and an
exit code, never a traceback; output paths and memory are checked before any work; output
files respect the umask.  Fault injection: kill -9 while filling and late in a discharge,
kill -9 and SIGTERM in 'silodem fill' (which keeps checkpoints), Ctrl-C and SIGTERM, a
corrupted checkpoint, a full disk (a small tmpfs, as root): no work lost beyond the last
checkpoint, resumed runs and fills identical to uninterrupted ones."""
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml

from silodem import preflight, runner
from silodem.provenance import write_atomic
from silodem.spec import load_spec

TINY = {"case": "A", "chi_f": 0.5, "n_particles": 600, "orifice_radius": 5.0e-3, "silo_radius": 12.0e-3,
        "discharge": {"steady_crossings": 100, "transient_mass_fraction": 0.05}, "seed": 5,
        "checkpoint": {"interval_wall_s": 0.3}}


def cli(*args, **kw):
    """Run the CLI in a subprocess; returns the CompletedProcess (text)."""
    return subprocess.run([sys.executable, "-m", "silodem.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=600, **kw)


def one_line_error(res, code=2):
    """The process failed with ``code`` and printed one 'silodem: ...' line (besides warnings
    and progress lines), no traceback."""
    import re
    assert res.returncode == code, res.stderr
    lines = res.stderr.splitlines()
    errors = [ln for ln in lines if ln.startswith("silodem: ")]
    other = [ln for ln in lines if not re.match(r"silodem: |warning: |\d\d:\d\d:\d\d |resuming from ", ln)]
    assert len(errors) == 1 and not other, res.stderr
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
    """The CLI's fill and run files get the test process's umask, a snapshot made under
    umask 022 is readable by others."""
    xyz = tmp_path / "f.xyz"
    res = cli("snapshot", fill_file, "--out", xyz, preexec_fn=lambda: os.umask(0o022))
    assert res.returncode == 0, res.stderr
    assert xyz.stat().st_mode & 0o777 == 0o644
    mask = os.umask(0o022)
    os.umask(mask)
    for path in (fill_file, run_file):
        assert path.stat().st_mode & 0o777 == 0o666 & ~mask, path


# ---------------------------------------------------------------- fault injection
def comparable(path):
    """The run file without its timing attributes (silodem.output.TIMING_ATTRS)."""
    import xarray as xr
    from silodem.output import TIMING_ATTRS
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    for key in TIMING_ATTRS:
        ds.attrs.pop(key, None)
    return ds


@pytest.fixture(scope="module")
def reference(spec_file):
    """The uninterrupted run of TINY."""
    out = spec_file.with_name("reference.nc")
    runner.run(load_spec(spec_file), out)
    return comparable(out)


def start(spec_file, out):
    return subprocess.Popen([sys.executable, "-m", "silodem.cli", "run", spec_file, "--out", out],
                            stderr=subprocess.PIPE, text=True)


def wait_for(proc, ready, what, timeout=300):
    deadline = time.monotonic() + timeout
    while not ready():
        assert proc.poll() is None, f"the run ended before {what}: {proc.stderr.read()}"
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.02)


@pytest.mark.parametrize("point", ["fill", "third checkpoint"])
def test_kill9_anywhere_resumes_to_the_same_file(spec_file, reference, tmp_path, point):
    """kill -9 while filling (nothing kept: the run starts again) and after the third
    checkpoint (test_silo_runs kills after the first): the same command ends with the file of
    an uninterrupted run (apart from timing attributes)."""
    import xarray as xr
    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    proc = start(spec_file, out)
    if point == "fill":
        wait_for(proc, lambda: "fill t=" in proc.stderr.readline(), "the fill")
        assert not ckpt.exists()
    else:
        stamps = set()

        def written():
            if ckpt.exists():
                stamps.add(ckpt.stat().st_mtime_ns)
            return len(stamps) >= 3
        wait_for(proc, written, point)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    proc.stderr.close()
    assert not out.exists() and ckpt.exists() == (point != "fill")
    res = cli("run", spec_file, "--out", out)
    assert res.returncode == 0, res.stderr
    assert ("resuming from" in res.stderr) == (point != "fill")
    assert not ckpt.exists()
    xr.testing.assert_identical(reference, comparable(out))


def same_fill(a_path, b_path):
    """Two fill files hold the same settled fill (apart from the wall time)."""
    import numpy as np
    from silodem.checkpoint import load_state
    a, b = load_state(a_path, "fill"), load_state(b_path, "fill")
    for name in ("positions", "velocities", "angular_velocities", "radii"):
        np.testing.assert_array_equal(getattr(a.system, name), getattr(b.system, name), err_msg=name)
    np.testing.assert_array_equal(a.species, b.species)
    assert (a.settle_time, a.height, a.bulk_volume_fraction) == (b.settle_time, b.height, b.bulk_volume_fraction)


def test_killed_fill_resumes_from_its_checkpoint_to_the_same_fill(spec_file, fill_file, tmp_path):
    """'silodem fill' keeps checkpoints: kill -9 after its second one, then SIGTERM (a batch
    system's time limit) after a later one (exit 143, one line saying what is kept); the same
    command resumes each time and ends with the fill of an uninterrupted 'silodem fill'."""
    out = tmp_path / "f.fill"
    ckpt = runner.checkpoint_path(out)
    for sig in (signal.SIGKILL, signal.SIGTERM):
        before = ckpt.stat().st_mtime_ns if ckpt.exists() else None
        stamps = set()

        def written():
            if ckpt.exists() and ckpt.stat().st_mtime_ns != before:
                stamps.add(ckpt.stat().st_mtime_ns)
            return len(stamps) >= 2
        proc = subprocess.Popen([sys.executable, "-m", "silodem.cli", "fill", spec_file, "--out", out],
                                stderr=subprocess.PIPE, text=True)
        wait_for(proc, written, "two fill checkpoints")
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
        assert not out.exists() and ckpt.exists()
        assert ("resuming from" in err) == (sig == signal.SIGTERM)
        if sig == signal.SIGTERM:
            line = one_line_error(subprocess.CompletedProcess(proc.args, proc.returncode, "", err), code=143)
            assert "s of fill) is kept: run the same command again to resume" in line
    res = cli("fill", spec_file, "--out", out)
    assert res.returncode == 0, res.stderr
    assert "resuming from" in res.stderr and not ckpt.exists()
    same_fill(fill_file, out)


def test_ctrl_c_while_filling_keeps_nothing_and_says_so(spec_file, tmp_path):
    """SIGINT during the fill of a run: exit 130, no checkpoint, one line saying so."""
    out = tmp_path / "r.nc"
    proc = start(spec_file, out)
    wait_for(proc, lambda: "fill t=" in proc.stderr.readline(), "the fill")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    line = one_line_error(subprocess.CompletedProcess(proc.args, proc.returncode, "", err), code=130)
    assert "no checkpoint was written yet" in line and "the same command starts afresh" in line
    assert not runner.checkpoint_path(out).exists()


def test_ctrl_c_and_sigterm_resume_to_the_same_file(spec_file, reference, tmp_path):
    """SIGINT then SIGTERM (a batch system's time limit) during the discharge: each writes a
    checkpoint at the next chunk boundary (exit 130, 143); the resumed run is identical."""
    import xarray as xr
    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    for sig, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        ckpt_before = ckpt.stat().st_mtime_ns if ckpt.exists() else None
        proc = start(spec_file, out)
        wait_for(proc, lambda: ckpt.exists() and ckpt.stat().st_mtime_ns != ckpt_before, "a checkpoint")
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
        line = one_line_error(subprocess.CompletedProcess(proc.args, proc.returncode, "", err), code=code)
        assert "is kept: run the same command again to resume" in line
    res = cli("run", spec_file, "--out", out, "--quiet")
    assert res.returncode == 0, res.stderr
    xr.testing.assert_identical(reference, comparable(out))


def test_corrupted_checkpoint_is_named_with_what_to_do(spec_file, tmp_path):
    """A checkpoint with bytes flipped inside (CRC error) is refused in one line with the
    advice to delete it or start afresh."""
    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    proc = start(spec_file, out)
    wait_for(proc, ckpt.exists, "a checkpoint")
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    proc.stderr.close()
    data = bytearray(ckpt.read_bytes())
    data[len(data) // 2: len(data) // 2 + 64] = bytes(64)
    ckpt.write_bytes(bytes(data))
    line = one_line_error(cli("run", spec_file, "--out", out))
    assert f"{ckpt} is not a usable silodem checkpoint file" in line and "delete it or start afresh" in line


def test_full_disk_keeps_the_previous_checkpoint(spec_file, reference, tmp_path):
    """On a small tmpfs filled up after the first checkpoint: later checkpoints fail with a
    warning and the previous one is kept intact; the final write fails with one error naming
    the kept checkpoint; with space again the same run resumes to the uninterrupted file."""
    import io
    import xarray as xr
    from silodem.checkpoint import load_state
    from silodem.progress import Progress
    disk = tmpfs(tmp_path / "disk", "16m")
    try:
        out = disk / "r.nc"
        ckpt = runner.checkpoint_path(out)
        filler = disk / "filler"

        class FillDisk(Progress):
            """Fills the disk once the first checkpoint is on it."""
            def update(self, text, force=False):
                if ckpt.exists() and not filler.exists():
                    self.first = ckpt.read_bytes()
                    # Unbuffered, so that no bytes wait in a buffer for close() to flush onto
                    # the full disk (a buffered writer raised ENOSPC again on close in CI).
                    with open(filler, "wb", buffering=0) as f:
                        try:
                            while f.write(bytes(1 << 16)):
                                pass
                        except OSError:
                            pass

        stream = io.StringIO()
        progress = FillDisk(stream=stream, quiet=True)
        spec = load_spec(spec_file)
        with pytest.raises(runner.OutputError, match=f"could not write the run file {out} .*the last checkpoint "
                                                     f"{ckpt} .* is kept: run the same command again"):
            runner.run(spec, out, progress=progress)
        assert "could not write the checkpoint" in stream.getvalue() and "the previous one" in stream.getvalue()
        assert ckpt.read_bytes() == progress.first and not out.exists()
        load_state(ckpt, "checkpoint", spec.digest())
        assert sorted(p.name for p in disk.iterdir()) == ["filler", "r.nc.checkpoint"]   # no temporary left
        filler.unlink()
        runner.run(spec, out)
        xr.testing.assert_identical(reference, comparable(out))
    finally:
        subprocess.run(["umount", "-l", disk], check=False)
