"""Closing the loop from Python: the drive inputs, the motor override, the state views, the
Gymnasium-style environments and the open-loop trot example."""
import os
import subprocess
import sys

import numpy as np
import pytest

import animat
from conftest import SOURCE_DIR, scene_path


def short(name):  # a scene measured over the second half of a short run
    return animat.Scene.load(scene_path(name), set={"analysis.settle_s": 0.1})


def lamprey(**kw):
    return animat.Experiment(short("lamprey_swim.toml"), **kw)


def test_views_are_read_only_and_follow_the_state():
    e = lamprey(duration=0.2)
    poses = e.link_poses
    before = poses.copy()
    with pytest.raises(ValueError):
        poses[0, 0] = 1.0
    e.step(50)
    assert not np.array_equal(poses, before)  # the same view, now the new state
    assert e.neuron_outputs.shape == (sum(b["count"] for b in e.units),)
    assert e.mn_outputs.shape == (100, 2)
    assert e.joint_angles.shape == (e.trunk_joints,)
    assert e.stance.shape == (0,)


def test_set_drive_and_segment_drive():
    e = lamprey(duration=0.2)
    assert e.drive["global"] == 0.4
    e.set_drive(global_=0.6, extra=0.0)
    assert np.all(e.segment_drive == 0.6)
    d = np.full((100, 2), 0.5)
    d[:, 0] += 0.1  # more drive on the left
    e.segment_drive = d
    assert np.array_equal(e.segment_drive, d)
    mn = [u for u in e.units if u["type"] == "MN" and u["side"] == "left"][0]
    assert e.unit_drive[mn["first_unit"]] == 0.6
    with pytest.raises(ValueError):
        e.segment_drive = np.zeros((3, 2))
    with pytest.raises(ValueError):
        e.set_drive(walking=0.5)  # the lamprey has no walking pathway


def test_drive_written_from_python_equals_the_scene_with_that_drive():
    scene = short("lamprey_swim.toml")
    a = animat.Experiment(scene.with_({"drive.global": 0.6, "drive.asymmetry": 0.05}), duration=0.5)
    b = animat.Experiment(scene, duration=0.5)
    b.set_drive(global_=0.6, asymmetry=0.05)
    a.run()
    b.run()
    assert np.array_equal(a.sample(), b.sample())


def test_motor_override_drives_the_body():
    e = lamprey(duration=0.3)
    joints = e.motor_command.shape[0]
    e.override_motor(np.full(joints, 0.8), np.zeros(joints))  # every left muscle on
    e.step(200)
    assert e.motor_overridden
    assert np.array_equal(e.motor_command[:, 0], np.full(joints, 0.8))
    assert np.all(e.joint_angles > 0.0)  # bent to the left everywhere
    with pytest.raises(ValueError):
        e.override_motor(np.zeros(joints + 1), np.zeros(joints + 1))
    with pytest.raises(ValueError):
        e.override_motor(np.full(joints, 2.0), np.zeros(joints))
    e.clear_motor_override()
    assert not e.motor_overridden


def test_lamprey_env_swims_forward():
    env = animat.LampreyEnv(short("lamprey_swim.toml"), control_interval_s=0.25, duration=4.0)
    obs, info = env.reset()
    assert obs.shape == (2 * 9 + 3,)
    assert list(env.action_low) == [0.0, -10.0, -10.0] and list(env.action_high) == [10.0, 10.0, 10.0]
    rewards, truncated, steps = [], False, 0
    while not truncated:
        obs, reward, terminated, truncated, info = env.step([0.4, 0.3, 0.0])
        assert not terminated
        rewards.append(reward)
        steps += 1
    assert steps == 16 and info["time_s"] == pytest.approx(4.0)
    assert np.mean(rewards[:4]) < 0.01 < 0.04 < np.mean(rewards[-4:])  # from rest to head first, m/s


def test_salamander_env_and_a_custom_reward():
    env = animat.SalamanderEnv(short("salamander_walk.toml"), control_interval_s=0.1, duration=0.5,
                               reward=lambda env, com: float(env.centre_of_mass()[0] - com[0]))
    obs, _ = env.reset()
    assert len(env.action_names) == 3
    obs, reward, terminated, truncated, info = env.step([0.0, 0.6, 0.0])
    assert np.isfinite(reward) and not terminated
    assert obs.shape == (2 * env.experiment.trunk_joints + 3,)


def test_environments_default_to_the_shipped_scenes():
    assert animat.LampreyEnv().scene.path.endswith("lamprey_swim.toml")
    assert animat.SalamanderEnv().scene.body == "salamander"
    with pytest.raises(ValueError):
        animat.LampreyEnv(animat.Scene())  # no body


def test_bad_calls_raise_and_views_keep_their_experiment():
    neural = animat.Experiment(animat.Scene().with_({"simulation.duration_s": 0.5, "analysis.settle_s": 0.1}))
    with pytest.raises(ValueError):
        neural.link_poses  # no body
    with pytest.raises(ValueError):
        neural.override_motor([0.0], [0.0])
    assert neural.neuron_outputs.shape[0] > 0 and neural.segment_drive.shape == (100, 2)
    with pytest.raises(animat.SceneError):
        animat.compare(animat.Scene())  # compare needs a body
    with pytest.raises(animat.SceneError) as e:
        animat.sweep(short("lamprey_swim.toml"), vary={"drive.nothing": [1, 2]})
    assert "drive.nothing" in str(e.value)
    poses = lamprey(duration=0.1).link_poses  # the Experiment lives on in its view
    import gc
    gc.collect()
    assert np.all(np.isfinite(poses)) and poses.shape == (10, 3)


def test_the_open_loop_trot_example_keeps_a_weak_trot_straight():
    # The example's map (docs/reproduction.md §7b): on the stiff trunk muscles weak strokes keep
    # the heading at any friction; on the shipped ones the same trot turns steadily on slippery
    # ground and keeps its heading on firm ground.
    example = os.path.join(SOURCE_DIR, "tools", "python", "examples", "open_loop_trot.py")

    def row(*args):
        out = subprocess.run([sys.executable, example, "--frequencies", "2.5", "--frictions", "0.2,0.5", *args],
                             check=True, capture_output=True, text=True).stdout.splitlines()
        assert out[0].split()[-2:] == ["0.20", "0.50"]
        return [float(x) for x in out[1].split()[1:]]

    weak = row("--peak", "0.2", "--set", "muscle.trunk.alpha=0.0099", "--set", "muscle.trunk.gamma=50")
    assert all(abs(h) < 0.05 for h in weak), weak
    slippery, firm = row()
    assert abs(slippery) > 3.0 and abs(firm) < 0.05, (slippery, firm)
