"""Runs from Python against `animat simulate`: the same metrics to the last bit, the same trace
as trace.csv prints it; stepping from Python equals the built-in loop; the GIL is released."""
import numpy as np
import pytest

import animat
from conftest import scene_path, ticks_while

# Short runs: the analysis window moved inside them, as a user's --set would.
LAMPREY = ("lamprey_swim.toml", {"analysis.settle_s": 1.0}, 3.0)
CHAIN = ("ekeberg_chain.toml", {"analysis.settle_s": 1.0, "drive.extra": 0.3}, 3.0)
SALAMANDER = ("salamander_walk.toml", {"analysis.settle_s": 1.0}, 3.0)


def cli_args(name, sets, duration):
    args = ["--scene", scene_path(name), "--duration", repr(duration)]
    for k, v in sets.items():
        args += ["--set", "%s=%r" % (k, v)]
    return tuple(args)


def python_run(name, sets, duration, **kw):
    return animat.simulate(animat.Scene.load(scene_path(name), set=sets), duration=duration, **kw)


def trace_text(value, column):
    # trace.csv: t_s with 12 significant digits, every other column with 9 (scenes/trace.hpp).
    return "%.*g" % (12 if column == 0 else 9, value)


@pytest.mark.parametrize("case", [LAMPREY, CHAIN, SALAMANDER], ids=["lamprey", "chain", "salamander"])
def test_metrics_and_trace_equal_the_command(case, simulate_cli):
    metrics, lines = simulate_cli(*cli_args(*case))
    run = python_run(*case)
    # Runs that measure something: a swimming wave, or a gait on four limbs.
    assert run.metrics["oscillating"] or run.metrics["gait"]["limbs_used"] == 4
    assert run.metrics == metrics  # every double, exactly
    header = [l for l in lines if l.startswith("#")]
    rows = [l for l in lines if not l.startswith("#")]
    assert rows[0].split(",") == run.columns
    data = rows[1:]
    assert len(data) == run.data.shape[0]
    for i, line in enumerate(data):
        fields = line.split(",")
        assert fields == [trace_text(v, c) for c, v in enumerate(run.data[i])], "row %d" % i
    assert header  # the header comments exist; write_trace reproduces the whole file:


def test_write_trace_is_the_commands_file(simulate_cli, tmp_path):
    _, lines = simulate_cli(*cli_args(*LAMPREY))
    run = python_run(*LAMPREY)
    run.write_trace(tmp_path / "trace.csv")
    assert (tmp_path / "trace.csv").read_text().splitlines() == lines


def test_named_trace_arrays():
    run = python_run(*SALAMANDER)
    n = run.data.shape[0]
    assert run.time[0] == 0.0 and np.all(np.diff(run.time) > 0)
    segments = run.scene.segments
    assert run.mn.shape == (n, segments + 4, 2)  # the salamander adds a flexor/extensor pair per limb
    assert run.link_poses.shape == (n, len(run.links), 3)
    assert run.joint_angles.shape[0] == n and run.joint_angles.shape[1] == len(run.links) - 1 - 4
    assert run.stance.shape == (n, 4) and run.stance.dtype == bool
    assert np.array_equal(run.mn[:, 0, 0], run.data[:, run.columns.index("mn_left_000")])
    with pytest.raises(ValueError):
        run.data[0, 0] = 1.0  # read-only


def test_experiment_stepped_from_python_equals_the_loop():
    name, sets, duration = LAMPREY
    scene = animat.Scene.load(scene_path(name), set=sets)
    run = animat.simulate(scene, duration=duration)
    exp = animat.Experiment(scene, duration=duration)
    rows = [exp.sample()]
    per_sample = round(float(scene["simulation.sample_interval_s"]) / exp.dt_s)
    more = True
    while more:  # one step per call, the user's loop
        more = exp.step()
        if exp.step_index % per_sample == 0:
            rows.append(exp.sample())
    assert exp.done and not exp.diverged
    assert exp.metrics() == run.metrics
    assert np.array_equal(np.array(rows), run.data)
    # Views follow the state.
    assert np.array_equal(exp.link_poses.ravel(), run.data[-1, [i for i, c in enumerate(run.columns) if c.startswith("link")]])


def test_experiment_step_n_equals_step_one():
    scene = animat.Scene.load(scene_path("lamprey_swim.toml"), set={"analysis.settle_s": 0.1})
    a = animat.Experiment(scene, duration=0.3)
    b = animat.Experiment(scene, duration=0.3)
    while a.step():
        pass
    while b.step(37):
        pass
    assert a.step_index == b.step_index == a.total_steps
    assert np.array_equal(a.sample(), b.sample())


def test_compare_and_sweep():
    scene = animat.Scene.load(scene_path("lamprey_swim.toml"), set={"analysis.settle_s": 0.5})
    c = animat.compare(scene, duration=1.0)
    assert c["samples_compared"] > 0 and np.isfinite(c["speed_rel_diff"])
    grid = scene.with_({"simulation.duration_s": 3.0, "analysis.settle_s": 1.0})
    one = animat.sweep(grid, vary={"drive.global": [0.3, 0.6]}, threads=1)
    two = animat.sweep(grid, vary={"drive.global": [0.3, 0.6]}, threads=2)
    assert list(one["drive.global"]) == [0.3, 0.6]
    for k in one:
        np.testing.assert_array_equal(one[k], two[k])
    assert one["frequency_hz"][1] > one["frequency_hz"][0]  # more drive, faster rhythm


def test_gil_is_released_while_a_run_steps():
    scene = animat.Scene.load(scene_path("lamprey_swim.toml"), set={"analysis.settle_s": 1.0})
    exp = animat.Experiment(scene, duration=20.0)  # about 0.2 s of C++
    assert ticks_while(exp.run) > 20
    assert exp.done
