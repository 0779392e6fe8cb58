"""benchmarks/discharge_step.py: a discharge job's speed over a fixed number of steps from a
saved run checkpoint, protocol included."""
import sys

import pytest

from conftest import ROOT, TINY

sys.path.insert(0, str(ROOT / "benchmarks"))
import discharge_step  # noqa: E402


def test_an_unknown_point_is_named_with_the_allowed_ones():
    with pytest.raises(SystemExit, match=r"'A_chi7_s1' is not a point of config/paper_points.yaml: allowed are \[.*'A_chi1_s1'"):
        discharge_step.point_spec("A_chi7_s1")


def test_measure_steps_whole_chunks_from_the_checkpoint(tiny_fill_file, tmp_path):
    """From a checkpoint of the tiny run, after one untimed chunk: at least the steps asked, in whole chunks of the
    protocol (those a replay of the checkpoint makes), the engine's rate above the job's (the
    protocol costs time), every rebuild counted."""
    from silodem import runner
    from silodem.checkpoint import load_state, save_state
    from silodem.discharge import Discharge
    from silodem.spec import load_spec

    spec = load_spec(TINY)
    disc = Discharge(spec, runner.load_fill(tiny_fill_file, spec))
    for _ in range(3):
        disc.run_chunk()
    path = tmp_path / "tiny.checkpoint"
    save_state(path, "checkpoint", spec.digest(), {"run": disc, "fill_wall_s": 0.0})
    out = discharge_step.measure(path, 1, 450)
    again = load_state(path, "checkpoint")["run"]
    again.run_chunk()
    first, rebuilds = again.steps_run, again.sim.rebuilds
    while again.steps_run - first < 450:
        again.run_chunk()
    assert out["grains"] == 600 and out["steps"] == again.steps_run - first >= 450
    assert out["engine_particle_steps_per_s"] > out["job_particle_steps_per_s"] > 0
    assert out["rebuilds_per_1000_steps"] == pytest.approx(1000 * (again.sim.rebuilds - rebuilds) / out["steps"])
