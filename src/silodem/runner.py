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

from .checkpoint import load_state, save_state
from .interrupt import Checked, Deferred, Interrupted
from .output import build_dataset
from .provenance import write_netcdf_atomic
from .preflight import check_memory, check_writable
from .progress import Progress
from .silo import Discharge, Fill, Pour, make_fill
from .snapshot import write_xyz
from .spec import RunSpec


def checkpoint_path(out) -> pathlib.Path:
    out = pathlib.Path(out)
    return out.with_name(out.name + ".checkpoint")


class OutputError(OSError):
    """A result file that could not be written after the work was done."""


def fill(spec: RunSpec, out, progress: Progress | None = None, fresh=False) -> Fill:
    """Make the settled fill of ``spec`` and save it to ``out``, with checkpoints (module doc)."""
    progress = progress or Progress(quiet=True)
    out = pathlib.Path(out)
    ckpt = checkpoint_path(out)
    check_writable(out, "fill file")
    check_writable(ckpt, "checkpoint")
    check_memory(spec.derived["n_particles"])
    if fresh:
        ckpt.unlink(missing_ok=True)
    with Deferred() as sig:
        saved = None                  # fill time [s] of the checkpoint on disk
        if ckpt.exists():
            pour = load_state(ckpt, "fill checkpoint", spec.fill_digest())
            saved = pour.system.time
            progress.done(f"resuming from {ckpt} at t = {saved:.4f} s of the fill")
        else:
            pour = Pour(spec)

        def chunk():
            pour.run_chunk()
            progress.update(pour.progress_text())

        saved = _advance(chunk, lambda: pour.status != "settled", lambda: pour.system.time, pour,
                         (ckpt, "fill checkpoint", spec.fill_digest()), "fill",
                         spec["checkpoint"]["interval_wall_s"], sig, progress, saved)
        f = pour.fill()
        try:
            save_state(out, "fill", spec.fill_digest(), f)
        except OSError as exc:
            try:
                save_state(ckpt, "fill checkpoint", spec.fill_digest(), pour)
                kept = f"the settled fill is saved in {ckpt}: fix the cause and run the same command again"
            except OSError:
                kept = _kept(ckpt, saved, "fill")
            raise OutputError(f"could not write the fill file {out} ({exc.strerror or exc}); {kept}") from None
    ckpt.unlink(missing_ok=True)
    progress.done(f"settled fill of {f.system.n_particles} grains, height {f.height:.4f} m, "
                  f"after {f.settle_time:.3f} s simulated ({f.wall_s:.1f} s wall) -> {out}")
    return f


def load_fill(path, spec: RunSpec) -> Fill:
    return load_state(path, "fill", spec.fill_digest())


def run(spec: RunSpec, out, fill_path=None, progress: Progress | None = None, fresh=False) -> pathlib.Path:
    """Discharge run of ``spec`` written to the netCDF file ``out``; returns its path."""
    progress = progress or Progress(quiet=True)
    out = pathlib.Path(out)
    ckpt = checkpoint_path(out)
    snap_every = spec["output"]["snapshot_interval"]
    check_writable(out, "run file")
    check_writable(ckpt, "checkpoint")
    if snap_every:
        check_writable(_snapshot_path(out, 0), "snapshot")
    check_memory(spec.derived["n_particles"])
    if fresh:
        ckpt.unlink(missing_ok=True)
    with Deferred() as sig:
        saved = None                  # discharge time [s] of the checkpoint on disk
        if ckpt.exists():
            state = load_state(ckpt, "checkpoint", spec.digest())
            disc, fill_wall_s = state["run"], state["fill_wall_s"]
            saved = disc.t
            progress.done(f"resuming from {ckpt} at t = {disc.t:.4f} s of discharge")
        else:
            try:
                f = load_fill(fill_path, spec) if fill_path else make_fill(spec, Checked(progress, sig))
            except KeyboardInterrupt:
                raise Interrupted(_kept(ckpt, None, "discharge", in_run_fill=True), sig.signum) from None
            disc, fill_wall_s = Discharge(spec, f), (0.0 if fill_path else f.wall_s)
        state = {"run": disc, "fill_wall_s": fill_wall_s}
        target = spec["discharge"]["steady_crossings"]

        def chunk():
            disc.run_chunk()
            if snap_every and disc.t >= disc.next_snapshot:
                _snapshot(disc, out, snap_every)
            progress.update(_progress_text(disc, target))

        saved = _advance(chunk, lambda: disc.status == "running", lambda: disc.t, state,
                         (ckpt, "checkpoint", spec.digest()), "discharge",
                         spec["checkpoint"]["interval_wall_s"], sig, progress, saved)
        try:
            write_netcdf_atomic(build_dataset(disc, spec, fill_wall_s), out)
        except (OSError, RuntimeError) as exc:
            try:
                save_state(ckpt, "checkpoint", spec.digest(), state)
                kept = (f"the finished run is saved in {ckpt}: fix the cause and run the same command again "
                        "to write the file")
            except OSError:
                kept = _kept(ckpt, saved, "discharge")
            raise OutputError(f"could not write the run file {out} ({getattr(exc, 'strerror', None) or exc}); "
                              f"{kept}") from None
    ckpt.unlink(missing_ok=True)
    progress.done(f"{disc.status}: {disc.next_uid} crossings, {disc.steady_crossings} steady, "
                  f"t = {disc.t:.4f} s, {disc.sim.n_particles * disc.steps_run / max(disc.wall_s, 1e-9):.3g} "
                  f"particle-steps/s -> {out}")
    return out


def _advance(chunk, running, sim_time, obj, where, what: str, interval: float, sig, progress: Progress, saved):
    """Call ``chunk()`` while ``running()``, saving ``obj`` to ``where`` = (checkpoint path, kind,
    digest) every ``interval`` [s] of wall time and, on a signal, once more before
    raising Interrupted (Ctrl-C: Interrupted saying what is kept).  ``sim_time()`` is the
    simulated time [s] of the ``what`` (fill or discharge); ``saved`` that of the checkpoint on
    disk (None: none), returned updated."""
    ckpt, kind, digest = where
    last_save = time.monotonic()
    try:
        while running():
            chunk()
            if sig.signum is not None:
                saved = _checkpoint(ckpt, kind, digest, obj, sim_time(), saved, progress)
                raise Interrupted(_kept(ckpt, saved, what), sig.signum)
            if time.monotonic() - last_save >= interval and running():
                saved = _checkpoint(ckpt, kind, digest, obj, sim_time(), saved, progress,
                                    f"; retrying in {interval:g} s")
                last_save = time.monotonic()
    except Interrupted:
        raise
    except KeyboardInterrupt:
        raise Interrupted(_kept(ckpt, saved, what), sig.signum) from None
    return saved


def _checkpoint(ckpt, kind: str, digest: str, obj, t: float, saved, progress: Progress, retry: str = ""):
    """Write the checkpoint ``obj`` of simulated time t [s]; returns t, or on failure (a full
    disk) warns and returns ``saved``, the time of the previous one still on disk (or None)."""
    try:
        save_state(ckpt, kind, digest, obj)
        return t
    except OSError as exc:
        kept = f"the previous one (t = {saved:.4f} s) is kept" if saved is not None else "none is kept yet"
        progress.warn(f"warning: could not write the checkpoint {ckpt} ({exc.strerror or exc}); {kept}{retry}")
        return saved


def _kept(ckpt, saved, what: str, in_run_fill=False) -> str:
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
