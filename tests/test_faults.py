"""Faults a user meets: every bad input or file ends in one line 'silodem: error: ...' and an
exit code, never a traceback; output paths and memory are checked before any work; output
files respect the umask; Ctrl-C, SIGTERM, a corrupted checkpoint and a full disk (a small
tmpfs, as root) lose no work beyond the last checkpoint, and resumed runs and fills equal
uninterrupted ones.  The CLI's main() runs in this process; the end-to-end tier kills real
processes with SIGKILL, SIGINT and SIGTERM."""
import os
import re
import signal
import subprocess
import time

import pytest
import xarray as xr

from conftest import TINY, assert_same_fill, comparable, one_line_error, silodem_popen, silodem_process, skip_or_fail
from silodem import preflight, runner
from silodem.progress import Progress
from silodem.provenance import write_atomic
from silodem.spec import load_spec


class WorkStarted(AssertionError):
    """Raised by the engine's entry points where a test expects no work to start."""


@pytest.fixture
def no_work(monkeypatch):
    """Make any fill, pour or fill-file load fail with WorkStarted."""
    from silodem import checkpoint

    def refuse(*args, **kw):
        raise WorkStarted("the work started before the check")
    for target, name in ((runner, "make_fill"), (runner, "Pour"), (runner, "load_fill"), (checkpoint, "load_state")):
        monkeypatch.setattr(target, name, refuse)


def tmpfs(path, size, *options):
    """Mount a tmpfs of ``size`` at ``path`` (root only); skip where that is impossible,
    except under CI, where it fails."""
    path.mkdir(parents=True, exist_ok=True)
    if os.geteuid() != 0:
        skip_or_fail("mounting a tmpfs needs root")
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", ",".join([f"size={size}", *options]), "tmpfs", path],
                         capture_output=True, text=True)
    if res.returncode:
        skip_or_fail(f"mount -t tmpfs failed: {res.stderr.strip()}")
    return path


# ---------------------------------------------------------------- output paths, before any work
def test_output_paths_are_checked_before_any_work(silodem_main, no_work, tiny_spec_file, tmp_path):
    """An existing directory as --out, a folder below a regular file, a checkpoint path or
    snapshot folder that cannot be made: refused before any fill starts, naming the path."""
    (tmp_path / "adir").mkdir()
    (tmp_path / "afile").write_text("")
    (tmp_path / "r.nc.checkpoint").mkdir()
    (tmp_path / "s.nc.snapshots").write_text("")
    spec = tiny_spec_file
    cases = [
        (("run", spec, "--out", tmp_path / "adir"), "run file .*adir is an existing directory"),
        (("fill", spec, "--out", tmp_path / "adir"), "fill file .*adir is an existing directory"),
        (("run", spec, "--out", tmp_path / "afile" / "x.nc"), "cannot write the run file .*afile/x.nc"),
        (("run", spec, "--out", tmp_path / "r.nc"), "checkpoint .*r.nc.checkpoint is an existing directory"),
        (("run", spec, "--out", tmp_path / "s.nc", "--set", "output.snapshot_interval=0.01"),
         "cannot write the snapshot .*s.nc.snapshots/frame00000.xyz"),
        (("snapshot", spec, "--out", tmp_path / "adir"), "snapshot .*adir is an existing directory"),
    ]
    for args, pattern in cases:
        line = one_line_error(*silodem_main(*args)[::2])
        assert re.search(pattern, line), (args, line)
    assert not (tmp_path / "r.nc").exists() and not (tmp_path / "s.nc").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders; covered by the tmpfs test")
def test_read_only_folder_is_refused_before_any_work(silodem_main, no_work, tiny_spec_file, tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        line = one_line_error(*silodem_main("run", tiny_spec_file, "--out", folder / "x.nc", "--quiet")[::2])
        assert "cannot write the run file" in line and "Permission denied" in line
    finally:
        folder.chmod(0o700)


def test_read_only_file_system_is_refused_before_any_work(silodem_main, no_work, tiny_spec_file, tmp_path):
    """A read-only mount (as root: a tmpfs mounted ro) is found before any work."""
    mnt = tmpfs(tmp_path / "ro", "1m", "ro")
    try:
        line = one_line_error(*silodem_main("fill", tiny_spec_file, "--out", mnt / "sub" / "x.fill", "--quiet")[::2])
        assert "cannot write the fill file" in line and "Read-only file system" in line
    finally:
        subprocess.run(["umount", mnt], check=False)


# ---------------------------------------------------------------- memory
def test_too_many_grains_are_refused_naming_the_estimate(silodem_main, no_work, tiny_spec_file, tmp_path,
                                                         monkeypatch):
    """n_particles: 1e9 (about 2,800 GiB of engine state) is refused before any allocation,
    naming the estimate and the memory available; a small run refused when memory is short."""
    line = one_line_error(*silodem_main("run", tiny_spec_file, "--out", tmp_path / "x.nc",
                                        "--set", "n_particles=1e9")[::2])
    assert "'n_particles' = 1000000000 needs about 2,79" in line and "GiB of memory available" in line
    monkeypatch.setattr(preflight, "available_memory", lambda: 200 * 2**20)
    with pytest.raises(preflight.PreflightError, match=r"'n_particles' = 600 needs about 0.3 GiB .* more than "
                                                        r"the 0.2 GiB of memory available"):
        runner.fill(load_spec(TINY), tmp_path / "x.fill")


# ---------------------------------------------------------------- bad files and YAML
def test_spec_values_of_the_wrong_type_end_in_one_line(silodem_main, no_work, tmp_path):
    """A list or mapping where the spec wants a name (the case preset, a choice), in a spec
    file or a --set: one line naming the key and the value, exit code 2, before any work."""
    spec = tmp_path / "spec.yaml"
    spec.write_text("case: [A]\nn_particles: 600\n")
    for args, text in ((("run", spec), "'case' = ['A'] is not a preset"),
                       (("fill", spec), "'case' = ['A'] is not a preset"),
                       (("run", spec, "--set", "case={A: 1}"), "'case' = {'A': 1} is not a preset"),
                       (("run", spec, "--set", "case=A", "--set", "fill.protocol=[dense]"),
                        "'fill.protocol' = ['dense'] is not allowed")):
        line = one_line_error(*silodem_main(*args, "--out", tmp_path / "x")[::2])
        assert text in line, (args, line)


def test_bad_yaml_and_files_end_in_one_line(silodem_main, tiny_spec_file, tiny_fill_file, tiny_run_file, tmp_path):
    """YAML syntax errors (file: named with its line; --set), Python tags, duplicate keys, a
    truncated or foreign checkpoint, 'info' on a fill, a text file or a truncated run file,
    'snapshot' and '--fill' given a file of the wrong kind: one line each, exit code 2."""
    def error(*args):
        return one_line_error(*silodem_main(*args)[::2])
    spec, fill, run = tiny_spec_file, tiny_fill_file, tiny_run_file
    bad = tmp_path / "bad.yaml"
    bad.write_text("case: A\nchi_f: [0.5\nn_particles: 10\n")
    assert f"run spec {bad} line 3" in error("run", bad, "--out", tmp_path / "x.nc")
    assert "override 'chi_f=[0.5' line 1" in error("run", spec, "--out", tmp_path / "x.nc", "--set", "chi_f=[0.5")
    bad.write_text("case: !!python/object/apply:os.system ['echo hacked']\n")
    assert "line 1, column 7: could not determine a constructor" in error("fill", bad, "--out", tmp_path / "x")
    bad.write_text("chi_f: 0.5\nn_particles: 600\nchi_f: 0.6\n")
    assert "line 3, column 1: duplicate key 'chi_f'" in error("fill", bad, "--out", tmp_path / "x")

    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    ckpt.write_bytes(fill.read_bytes()[:5000])                            # truncated
    line = error("run", spec, "--out", out, "--quiet")
    assert "is not a usable silodem checkpoint file" in line and "delete it or start afresh with --fresh" in line
    ckpt.write_bytes(fill.read_bytes())                                   # a fill, not a checkpoint
    assert "is a silodem fill file, not a checkpoint file" in error("run", spec, "--out", out)
    ckpt.write_bytes(run.read_bytes())                                    # a netCDF file
    assert "not a usable silodem checkpoint file" in error("run", spec, "--out", out)

    assert "not a complete silodem run file" in error("info", fill)
    assert "not a complete silodem run file" in error("info", spec)
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(run.read_bytes()[:4000])
    assert "not a complete silodem run file" in error("info", truncated)
    foreign = tmp_path / "foreign.nc"
    xr.Dataset({"a": ("x", [1.0])}).to_netcdf(foreign)
    assert "is a netCDF file but not a silodem run file" in error("info", foreign)
    assert "run file" in error("info", tmp_path / "missing.nc")

    assert "not a usable silodem fill file" in error("snapshot", run, "--out", tmp_path / "a.xyz")
    line = error("run", spec, "--out", tmp_path / "y.nc", "--fill", run)
    assert "not a usable silodem fill file" in line and "make one for this spec with 'silodem fill'" in line
    line = error("run", spec, "--out", tmp_path / "y.nc", "--fill", fill, "--set", "chi_f=0.4")
    assert "different run spec; make one for this spec with 'silodem fill'" in line and "--fresh" not in line


def test_version_help_and_info(silodem_main, tiny_run_file, capsys):
    """--version; --help names the automatic resume and the exit codes; 'info' on a run."""
    from silodem.cli import main
    for args in (["--version"], ["run", "--help"]):
        with pytest.raises(SystemExit) as stop:
            main(args)
        assert stop.value.code == 0
    text = capsys.readouterr().out
    assert text.startswith("silodem 0.")
    assert "OUT.checkpoint" in text and "resumes" in text and "exit codes" in text and "130" in text
    code, out, _ = silodem_main("info", tiny_run_file)
    assert code == 0 and "W = " in out and "completed" in out


# ---------------------------------------------------------------- umask
@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_output_files_respect_the_umask(tmp_path, mask, mode):
    """Run files, fills, checkpoints, snapshots and tables are created 0666 & ~umask (they
    were 0600 whatever the umask, unreadable by colleagues on a shared file system)."""
    import pandas as pd
    from silodem.provenance import write_csv_atomic
    old = os.umask(mask)
    try:
        write_atomic(tmp_path / "a.bin", lambda tmp: open(tmp, "w").close())
        write_csv_atomic(pd.DataFrame({"a": [1]}), tmp_path / "t.csv")
    finally:
        os.umask(old)
    for name in ("a.bin", "t.csv"):
        assert (tmp_path / name).stat().st_mode & 0o777 == mode, name


def test_cli_outputs_respect_the_umask(silodem_main, tiny_fill_file, tiny_run_file, tmp_path):
    """The fill and run files get the process's umask; a snapshot made under umask 022 is
    readable by others."""
    xyz = tmp_path / "f.xyz"
    old = os.umask(0o022)
    try:
        assert silodem_main("snapshot", tiny_fill_file, "--out", xyz)[0] == 0
    finally:
        os.umask(old)
    assert xyz.stat().st_mode & 0o777 == 0o644
    for path in (tiny_fill_file, tiny_run_file):
        assert path.stat().st_mode & 0o777 == 0o666 & ~old, path


# ---------------------------------------------------------------- interruptions in this process
class SignalAt(Progress):
    """A quiet Progress that sends this process ``signum`` at its ``at``-th update of the
    ``phase`` ('fill' or 'discharge'; one update per chunk of steps), as Ctrl-C or a batch
    system's time limit would between two chunks."""

    def __init__(self, at: int, signum=signal.SIGINT, phase="discharge"):
        super().__init__(quiet=True)
        self.at, self.signum, self.phase, self.calls = at, signum, phase, 0

    def update(self, text, force=False):
        if text.startswith("fill") == (self.phase == "fill"):
            self.calls += 1
            if self.calls == self.at:
                os.kill(os.getpid(), self.signum)


def test_ctrl_c_while_filling_keeps_nothing_and_says_so(tiny_spec_file, tmp_path):
    """SIGINT during the fill of a run: Interrupted (exit 130), no checkpoint, saying so."""
    from silodem.cli import describe
    from silodem.interrupt import Interrupted
    out = tmp_path / "r.nc"
    with pytest.raises(Interrupted) as stop:
        runner.run(load_spec(tiny_spec_file), out, progress=SignalAt(3, phase="fill"))
    text, code = describe(stop.value)
    assert code == 130 and "no checkpoint was written yet" in text and "the same command starts afresh" in text
    assert not runner.checkpoint_path(out).exists() and not out.exists()


def test_ctrl_c_and_sigterm_resume_to_the_same_file(tiny_spec_file, tiny_fill_file, tiny_reference, tmp_path):
    """SIGINT, then SIGTERM, during the discharge of a run from the shared fill: each stops at
    the next chunk boundary with a checkpoint there (exit 130, 143, saying what is kept); the
    run resumed from it, twice, ends with the file of the uninterrupted run (which made the
    same fill itself)."""
    from silodem.cli import describe
    from silodem.interrupt import Interrupted
    spec = load_spec(tiny_spec_file)
    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    for signum, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        with pytest.raises(Interrupted) as stop:
            runner.run(spec, out, fill_path=tiny_fill_file, progress=SignalAt(20, signum))
        text, exit_code = describe(stop.value)
        assert exit_code == code and "is kept: run the same command again to resume" in text, text
        assert ckpt.exists() and not out.exists()
    runner.run(spec, out)
    assert not ckpt.exists()
    xr.testing.assert_identical(tiny_reference, comparable(out))


def test_corrupted_checkpoint_is_named_with_what_to_do(silodem_main, tiny_spec_file, tiny_fill_file, tmp_path):
    """A checkpoint with bytes flipped inside (CRC error) is refused in one line with the
    advice to delete it or start afresh."""
    from silodem.interrupt import Interrupted
    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    with pytest.raises(Interrupted):
        runner.run(load_spec(tiny_spec_file), out, fill_path=tiny_fill_file, progress=SignalAt(5))
    data = bytearray(ckpt.read_bytes())
    middle = slice(len(data) // 2, len(data) // 2 + 64)
    data[middle] = bytes(b ^ 0xFF for b in data[middle])              # every bit of 64 bytes flipped
    ckpt.write_bytes(bytes(data))
    line = one_line_error(*silodem_main("run", tiny_spec_file, "--out", out)[::2])
    assert f"{ckpt} is not a usable silodem checkpoint file" in line and "delete it or start afresh" in line


def test_a_failed_checkpoint_write_keeps_the_previous_one(tiny_spec_file, tiny_fill_file, tiny_reference, tmp_path,
                                                          monkeypatch):
    """A checkpoint that cannot be written (ENOSPC raised half-way through the write) warns
    and keeps the previous one intact, with no temporary file left; the run stopped after it
    names that checkpoint, and resumed from it ends with the uninterrupted file.  (The real
    full disk: test_full_disk_keeps_the_previous_checkpoint.)"""
    import errno
    import io
    from silodem import state
    from silodem.interrupt import Interrupted
    spec = load_spec(tiny_spec_file)
    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    with pytest.raises(Interrupted):
        runner.run(spec, out, fill_path=tiny_fill_file, progress=SignalAt(20))
    first = ckpt.read_bytes()
    real_dump = state.dump

    def disk_full(f, *args):
        real_dump(io.BytesIO(), *args)
        f.write(first[:1000])
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(state, "dump", disk_full)
    stream = io.StringIO()
    progress = SignalAt(20)
    progress.stream = stream
    with pytest.raises(Interrupted, match=f"the last checkpoint {ckpt} .* is kept"):
        runner.run(spec, out, progress=progress)
    assert "could not write the checkpoint" in stream.getvalue() and "the previous one" in stream.getvalue()
    assert ckpt.read_bytes() == first and sorted(p.name for p in tmp_path.iterdir()) == ["r.nc.checkpoint"]
    monkeypatch.setattr(state, "dump", real_dump)
    runner.run(spec, out)
    xr.testing.assert_identical(tiny_reference, comparable(out))


@pytest.mark.slow
def test_full_disk_keeps_the_previous_checkpoint(checkpointed_spec_file, checkpointed_reference, tmp_path):
    """On a small tmpfs (a real file system, as root) filled up after the first checkpoint:
    later checkpoints fail with a warning and the previous one is kept intact; the final write
    fails with one error naming the kept checkpoint; with space again the same run resumes to
    the uninterrupted file."""
    import io
    from silodem.checkpoint import load_state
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
                    # the full disk (a buffered writer raised ENOSPC again on close).
                    with open(filler, "wb", buffering=0) as f:
                        try:
                            while f.write(bytes(1 << 16)):
                                pass
                        except OSError:
                            pass

        stream = io.StringIO()
        progress = FillDisk(stream=stream, quiet=True)
        spec = load_spec(checkpointed_spec_file)
        with pytest.raises(runner.OutputError, match=f"could not write the run file {out} .*the last checkpoint "
                                                     f"{ckpt} .* is kept: run the same command again"):
            runner.run(spec, out, progress=progress)
        assert "could not write the checkpoint" in stream.getvalue() and "the previous one" in stream.getvalue()
        assert ckpt.read_bytes() == progress.first and not out.exists()
        load_state(ckpt, "checkpoint", spec.digest())
        assert sorted(p.name for p in disk.iterdir()) == ["filler", "r.nc.checkpoint"]   # no temporary left
        filler.unlink()
        runner.run(spec, out)
        xr.testing.assert_identical(checkpointed_reference, comparable(out))
    finally:
        subprocess.run(["umount", "-l", disk], check=False)


# ---------------------------------------------------------------- real processes killed (end-to-end tier)
def wait_for(proc, ready, what, timeout=300):
    """Poll ``ready()`` until it holds; fail if ``proc`` ends first (or after ``timeout`` s,
    a guard against a hung test, not a measurement)."""
    deadline = time.monotonic() + timeout
    while not ready():
        assert proc.poll() is None, f"the process ended before {what}: {proc.stderr.read()}"
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.02)


def checkpoints_written(ckpt, n, before=None):
    """A predicate: at least ``n`` checkpoints (distinct modification times, other than
    ``before``) have been seen at ``ckpt``."""
    stamps = set()

    def seen():
        if ckpt.exists():
            stamp = ckpt.stat().st_mtime_ns
            if stamp != before:
                stamps.add(stamp)
        return len(stamps) >= n
    return seen


@pytest.mark.slow
@pytest.mark.parametrize("point", ["fill", "third checkpoint"])
def test_kill9_anywhere_resumes_to_the_same_file(checkpointed_spec_file, checkpointed_reference, tmp_path, point):
    """kill -9 while filling (nothing kept: the run starts again) and after the third
    checkpoint of the discharge: the same command ends with the file of an uninterrupted run
    in this process (apart from timing attributes)."""
    spec = checkpointed_spec_file
    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    proc = silodem_popen("run", spec, "--out", out)
    if point == "fill":
        wait_for(proc, lambda: "fill t=" in proc.stderr.readline(), "the fill")
        assert not ckpt.exists()
    else:
        wait_for(proc, checkpoints_written(ckpt, 3), point)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL and not out.exists() and ckpt.exists() == (point != "fill")
    res = silodem_process("run", spec, "--out", out)
    assert res.returncode == 0, res.stderr
    assert ("resuming from" in res.stderr) == (point != "fill")
    assert not ckpt.exists()
    xr.testing.assert_identical(checkpointed_reference, comparable(out))


@pytest.mark.slow
def test_killed_fill_resumes_from_its_checkpoint_to_the_same_fill(checkpointed_spec_file, tmp_path):
    """'silodem fill' keeps checkpoints: kill -9 after its second one, then SIGTERM (a batch
    system's time limit) after a later one (exit 143, one line saying what is kept); the same
    command resumes each time and ends with the fill made uninterrupted in this process."""
    from silodem.checkpoint import load_state
    spec = checkpointed_spec_file
    uninterrupted = tmp_path / "uninterrupted.fill"
    runner.fill(load_spec(spec), uninterrupted)
    out = tmp_path / "f.fill"
    ckpt = runner.checkpoint_path(out)
    for sig in (signal.SIGKILL, signal.SIGTERM):
        before = ckpt.stat().st_mtime_ns if ckpt.exists() else None
        proc = silodem_popen("fill", spec, "--out", out)
        wait_for(proc, checkpoints_written(ckpt, 2, before), "two fill checkpoints")
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
        assert not out.exists() and ckpt.exists()
        assert ("resuming from" in err) == (sig == signal.SIGTERM)
        if sig == signal.SIGTERM:
            line = one_line_error(proc.returncode, err, expected_code=143)
            assert "s of fill) is kept: run the same command again to resume" in line
    res = silodem_process("fill", spec, "--out", out)
    assert res.returncode == 0, res.stderr
    assert "resuming from" in res.stderr and not ckpt.exists()
    a, b = load_state(uninterrupted, "fill"), load_state(out, "fill")
    assert_same_fill(a, b)


@pytest.mark.slow
def test_signals_to_a_running_process_resume_to_the_same_file(checkpointed_spec_file, checkpointed_reference,
                                                               tmp_path):
    """A real 'silodem run' process (numba threads busy) sent SIGINT, then SIGTERM, during the
    discharge: each writes a checkpoint at the next chunk boundary (exit 130, 143); the run
    resumed from it ends with the uninterrupted file."""
    spec = checkpointed_spec_file
    out = tmp_path / "r.nc"
    ckpt = runner.checkpoint_path(out)
    for sig, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        before = ckpt.stat().st_mtime_ns if ckpt.exists() else None
        proc = silodem_popen("run", spec, "--out", out)
        wait_for(proc, checkpoints_written(ckpt, 1, before), "a checkpoint")
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
        line = one_line_error(proc.returncode, err, expected_code=code)
        assert "is kept: run the same command again to resume" in line
    res = silodem_process("run", spec, "--out", out, "--quiet")
    assert res.returncode == 0, res.stderr
    xr.testing.assert_identical(checkpointed_reference, comparable(out))
