"""Run a silo discharge end to end: fill (or load one), discharge, checkpoints, output file.

A run started again with the same spec and output path resumes from its checkpoint
(``OUT.checkpoint``, written every ``checkpoint.interval_wall_s`` of wall time at a chunk
boundary) and ends with the same result as an uninterrupted run.
"""
from __future__ import annotations

import pathlib
import time

from .checkpoint import load_state, save_state
from .output import build_dataset, write_netcdf_atomic
from .progress import Progress
from .silo import Discharge, Fill, make_fill
from .snapshot import write_xyz
from .spec import RunSpec


def checkpoint_path(out) -> pathlib.Path:
    out = pathlib.Path(out)
    return out.with_name(out.name + ".checkpoint")


def fill(spec: RunSpec, out, progress: Progress | None = None) -> Fill:
    """Make the settled fill of ``spec`` and save it to ``out``."""
    progress = progress or Progress(quiet=True)
    f = make_fill(spec, progress)
    save_state(out, "fill", spec.fill_digest(), f)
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
    if fresh:
        ckpt.unlink(missing_ok=True)
    if ckpt.exists():
        state = load_state(ckpt, "checkpoint", spec.digest())
        disc, fill_wall_s = state["run"], state["fill_wall_s"]
        progress.done(f"resuming from {ckpt} at t = {disc.t:.4f} s of discharge")
    else:
        f = load_fill(fill_path, spec) if fill_path else make_fill(spec, progress)
        disc, fill_wall_s = Discharge(spec, f), (0.0 if fill_path else f.wall_s)
    interval = spec["checkpoint"]["interval_wall_s"]
    snap_every = spec["output"]["snapshot_interval"]
    last_save = time.monotonic()
    target = spec["discharge"]["steady_crossings"]
    while disc.status == "running":
        disc.run_chunk()
        if snap_every and disc.t >= disc.next_snapshot:
            _snapshot(disc, out, snap_every)
        progress.update(_progress_text(disc, target))
        if time.monotonic() - last_save >= interval and disc.status == "running":
            save_state(ckpt, "checkpoint", spec.digest(), {"run": disc, "fill_wall_s": fill_wall_s})
            last_save = time.monotonic()
    write_netcdf_atomic(build_dataset(disc, spec, fill_wall_s), out)
    ckpt.unlink(missing_ok=True)
    progress.done(f"{disc.status}: {disc.next_uid} crossings, {disc.steady_crossings} steady, "
                  f"t = {disc.t:.4f} s, {disc.sim.n_particles * disc.steps_run / max(disc.wall_s, 1e-9):.3g} "
                  f"particle-steps/s -> {out}")
    return out


def _progress_text(disc: Discharge, target: int) -> str:
    head = f"t={disc.t:.4f} s  crossings={disc.next_uid}"
    if disc.steady_start is None:
        return head + "  (start-up transient)"
    spent = disc.wall_s - disc.wall_at_steady_start
    rate = disc.steady_crossings / spent if spent > 0 else 0.0
    eta = f"{(target - disc.steady_crossings) / rate:.0f} s" if rate > 0 else "?"
    return head + f"  steady={disc.steady_crossings}/{target}  reinserted={disc.reinserted}  ETA {eta}"


def _snapshot(disc: Discharge, out, every) -> None:
    k = int(round(disc.t / every))
    folder = out.with_name(out.name + ".snapshots")
    write_xyz(folder / f"frame{k:05d}.xyz", disc.sim.positions, disc.sim.radii, disc.species, disc.t)
    disc.next_snapshot = (k + 1) * every
