"""Run a silo discharge end to end: fill (or load one), discharge, checkpoints, output file.

A fill (``fill``) or run (``run``) started again with the same spec and output path resumes
from its checkpoint (``OUT.checkpoint``, written every ``checkpoint.interval_wall_s`` of wall
time at a chunk boundary) and ends with the same result as an uninterrupted one (a run that
makes its own fill checkpoints only its discharge: make long fills with ``fill``).  Every output path and the
memory are checked before any work; a checkpoint that cannot be written (a full disk) keeps
the previous one and the run goes on; a final file that cannot be written leaves the finished
state in the checkpoint where it can.  Ctrl-C or SIGTERM stops at the next chunk boundary,
writes a checkpoint there and says how to resume (silodem.interrupt).
"""
from __future__ import annotations

import pathlib
import time
from dataclasses import dataclass
from typing import Callable

from .checkpoint import load_state, save_state
from .interrupt import Checked, Deferred, Interrupted
from .output import build_dataset
from .provenance import write_netcdf_atomic
from .preflight import check_memory, check_writable
from .progress import Progress
from .discharge import Discharge
from .filling import Fill, Pour, make_fill
from .snapshot import write_xyz
from .spec import RunSpec


def checkpoint_path(out) -> pathlib.Path:
    """The checkpoint beside the output file ``out``: ``OUT.checkpoint``."""
    out = pathlib.Path(out)
    return out.with_name(out.name + ".checkpoint")


class OutputError(OSError):
    """A result file that could not be written after the work was done."""


@dataclass
class _Work:
    """One checkpointed piece of work, a fill or a discharge (``what``): ``chunk()`` advances
    it while ``running()``; ``state`` is saved to ``checkpoint`` as ``kind`` with the spec
    ``digest`` every ``interval`` [s] of wall time; ``sim_time()`` is its simulated time [s];
    ``saved`` that of the checkpoint on disk (None: none)."""
    what: str
    checkpoint: pathlib.Path
    kind: str
    digest: str
    interval: float
    chunk: Callable = None
    running: Callable = None
    sim_time: Callable = None
    state: object = None
    saved: float | None = None

    def save(self) -> None:
        """Write ``state`` to the checkpoint."""
        save_state(self.checkpoint, self.kind, self.digest, self.state)


def _prepare(out: pathlib.Path, what: str, spec: RunSpec, fresh: bool, more=()) -> pathlib.Path:
    """Check, before any work, that ``out`` (a ``what``), its checkpoint and the paths of
    ``more`` ((path, what) pairs) can be written and that the grains fit in memory; with
    ``fresh``, drop the checkpoint.  Returns the checkpoint's path."""
    ckpt = checkpoint_path(out)
    for path, kind in ((out, what), (ckpt, "checkpoint"), *more):
        check_writable(path, kind)
    check_memory(spec.derived["n_particles"])
    if fresh:
        ckpt.unlink(missing_ok=True)
    return ckpt


def _write_or_keep(work: _Work, write: Callable, out, what: str, finished: str) -> None:
    """``write()`` the result file ``out`` (a ``what``); if that fails, keep the finished state
    in the checkpoint where it can be written (``finished``, with {ckpt}, says so), else the
    last one, and raise OutputError saying which."""
    try:
        write()
    except (OSError, RuntimeError) as exc:
        try:
            work.save()
            kept = finished.format(ckpt=work.checkpoint)
        except OSError:
            kept = _what_is_kept(work.checkpoint, work.saved, work.what)
        raise OutputError(f"could not write the {what} {out} ({getattr(exc, 'strerror', None) or exc}); "
                          f"{kept}") from None


def fill(spec: RunSpec, out, progress: Progress | None = None, fresh=False) -> Fill:
    """Make the settled fill of ``spec`` and save it to ``out``, with checkpoints (module doc)."""
    progress = progress or Progress(quiet=True)
    out = pathlib.Path(out)
    work = _Work("fill", _prepare(out, "fill file", spec, fresh), "fill checkpoint", spec.fill_digest(),
                 spec["checkpoint"]["interval_wall_s"])
    with Deferred() as sig:
        if work.checkpoint.exists():
            pour = load_state(work.checkpoint, work.kind, work.digest)
            work.saved = pour.system.time
            progress.done(f"resuming from {work.checkpoint} at t = {work.saved:.4f} s of the fill")
        else:
            pour = Pour(spec)

        def chunk():
            pour.run_chunk()
            progress.update(pour.progress_text())

        work.chunk, work.running, work.sim_time, work.state = (
            chunk, lambda: pour.status != "settled", lambda: pour.system.time, pour)
        _advance(work, sig, progress)
        f = pour.fill()
        _write_or_keep(work, lambda: save_state(out, "fill", spec.fill_digest(), f), out, "fill file",
                       "the settled fill is saved in {ckpt}: fix the cause and run the same command again")
    work.checkpoint.unlink(missing_ok=True)
    progress.done(f"settled fill of {f.system.n_particles} grains, height {f.height:.4f} m, "
                  f"after {f.settle_time:.3f} s simulated ({f.wall_s:.1f} s wall) -> {out}")
    return f


def load_fill(path, spec: RunSpec) -> Fill:
    """The settled fill saved at ``path``, checked to be ``spec``'s."""
    return load_state(path, "fill", spec.fill_digest())


def run(spec: RunSpec, out, fill_path=None, progress: Progress | None = None, fresh=False) -> pathlib.Path:
    """Discharge run of ``spec`` written to the netCDF file ``out``; returns its path."""
    progress = progress or Progress(quiet=True)
    out = pathlib.Path(out)
    snap_every = spec["output"]["snapshot_interval"]
    more = [(_snapshot_path(out, 0), "snapshot")] if snap_every else []
    work = _Work("discharge", _prepare(out, "run file", spec, fresh, more), "checkpoint", spec.digest(),
                 spec["checkpoint"]["interval_wall_s"])
    with Deferred() as sig:
        if work.checkpoint.exists():
            state = load_state(work.checkpoint, work.kind, work.digest)
            disc, fill_wall_s = state["run"], state["fill_wall_s"]
            work.saved = disc.t
            progress.done(f"resuming from {work.checkpoint} at t = {disc.t:.4f} s of discharge")
        else:
            try:
                f = load_fill(fill_path, spec) if fill_path else make_fill(spec, Checked(progress, sig))
            except KeyboardInterrupt:
                raise Interrupted(_what_is_kept(work.checkpoint, None, "discharge", in_run_fill=True),
                                  sig.signum) from None
            disc, fill_wall_s = Discharge(spec, f), (0.0 if fill_path else f.wall_s)
        target = spec["discharge"]["steady_crossings"]

        def chunk():
            disc.run_chunk()
            if snap_every and disc.t >= disc.next_snapshot:
                _snapshot(disc, out, snap_every)
            progress.update(_progress_text(disc, target))

        work.chunk, work.running, work.sim_time, work.state = (
            chunk, lambda: disc.status == "running", lambda: disc.t, {"run": disc, "fill_wall_s": fill_wall_s})
        _advance(work, sig, progress)
        _write_or_keep(work, lambda: write_netcdf_atomic(build_dataset(disc, spec, fill_wall_s), out), out,
                       "run file", "the finished run is saved in {ckpt}: fix the cause and run the same command "
                       "again to write the file")
    work.checkpoint.unlink(missing_ok=True)
    progress.done(f"{disc.status}: {disc.next_uid} crossings, {disc.steady_crossings} steady, "
                  f"t = {disc.t:.4f} s, {disc.sim.n_particles * disc.steps_run / max(disc.wall_s, 1e-9):.3g} "
                  f"particle-steps/s -> {out}")
    return out


def _advance(work: _Work, sig, progress: Progress) -> None:
    """Call ``work.chunk()`` while ``work.running()``, checkpointing every ``work.interval``
    [s] of wall time and, on a signal, once more before raising Interrupted (Ctrl-C:
    Interrupted saying what is kept); ``work.saved`` follows the checkpoint on disk."""
    last_save = time.monotonic()
    try:
        while work.running():
            work.chunk()
            if sig.signum is not None:
                _checkpoint(work, progress)
                raise Interrupted(_what_is_kept(work.checkpoint, work.saved, work.what), sig.signum)
            if time.monotonic() - last_save >= work.interval and work.running():
                _checkpoint(work, progress, f"; retrying in {work.interval:g} s")
                last_save = time.monotonic()
    except Interrupted:
        raise
    except KeyboardInterrupt:
        raise Interrupted(_what_is_kept(work.checkpoint, work.saved, work.what), sig.signum) from None


def _checkpoint(work: _Work, progress: Progress, retry: str = "") -> None:
    """Write the checkpoint of ``work`` at its simulated time; on failure (a full disk) warn
    and keep ``work.saved``, the time of the previous one still on disk (or None)."""
    try:
        work.save()
        work.saved = work.sim_time()
    except OSError as exc:
        kept = f"the previous one (t = {work.saved:.4f} s) is kept" if work.saved is not None else "none is kept yet"
        progress.warn(f"warning: could not write the checkpoint {work.checkpoint} ({exc.strerror or exc}); "
                      f"{kept}{retry}")


def _what_is_kept(ckpt, saved, what: str, in_run_fill=False) -> str:
    """What an interrupted fill or discharge (``what``) leaves, and how to go on."""
    if in_run_fill:
        return ("no checkpoint was written yet (a run that makes its own fill checkpoints only its discharge; "
                "'silodem fill' keeps checkpoints): the same command starts afresh")
    if saved is None:
        return (f"no checkpoint was written yet (the first comes checkpoint.interval_wall_s into the "
                f"{what}): the same command starts afresh")
    return (f"the last checkpoint {ckpt} (t = {saved:.4f} s of {what}) is kept: run the same command "
            "again to resume from it")


def _progress_text(disc: Discharge, target: int) -> str:
    head = f"t={disc.t:.4f} s  crossings={disc.next_uid}"
    if disc.steady_start is None:
        return head + "  (start-up transient)"
    spent = disc.wall_s - disc.wall_at_steady_start
    rate = disc.steady_crossings / spent if spent > 0 else 0.0
    eta = f"{max(target - disc.steady_crossings, 0) / rate:.0f} s" if rate > 0 else "?"
    return head + f"  steady={disc.steady_crossings}/{target}  reinserted={disc.reinserted}  ETA {eta}"


def _snapshot_path(out, k: int) -> pathlib.Path:
    return out.with_name(out.name + ".snapshots") / f"frame{k:05d}.xyz"


def _snapshot(disc: Discharge, out, every) -> None:
    k = int(round(disc.t / every))
    write_xyz(_snapshot_path(out, k), disc.sim.positions, disc.sim.radii, disc.species, disc.t)
    disc.next_snapshot = (k + 1) * every
