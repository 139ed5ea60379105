"""Gymnasium-style environments over animat.Experiment, with no dependency on Gymnasium.

``reset()`` returns ``(observation, info)`` and ``step(action)`` returns ``(observation, reward,
terminated, truncated, info)``, as Gymnasium's API does. The action is the brainstem drive,
held for one control interval:

* LampreyEnv:    [global, extra, asymmetry]   (the scene keys drive.global, drive.extra, drive.asymmetry)
* SalamanderEnv: [global, walking, asymmetry] (the swimming pathway's drive.global, the walking
  pathway's drive.walking, and drive.asymmetry)

The observation is the trunk's joint angles (rad) and rates (rad/s), then the head's velocity in
its own frame: forward (m/s), to its left (m/s) and its turning rate (rad/s). The reward of a
step is the forward speed of the centre of mass over the interval (its displacement along the
head's heading at the interval's start, m/s) unless ``reward(env, previous_com)`` is given. An
episode terminates when the body diverges and is truncated at the scene's
simulation.duration_s. Actions outside the keys' ranges (action_low, action_high) are clipped.
"""
import math
import os

import numpy as np

from ._animat import Experiment, Scene, keys, scenes_dir


class _LocomotionEnv:
    action_names = ()
    action_keys = ()

    default_scene = None

    def __init__(self, scene=None, control_interval_s=0.05, duration=None, reward=None, backend=None):
        if scene is None:
            scene = os.path.join(scenes_dir(), self.default_scene)
        self.scene = scene if isinstance(scene, Scene) else Scene.load(scene)
        if not self.scene.closed_loop:
            raise ValueError("%s: an environment needs a body (body.kind = lamprey or salamander)" % self.scene.path)
        self._duration = duration
        self._backend = backend
        self._reward = reward
        steps = control_interval_s / self.scene.dt_s
        self.steps_per_action = max(1, int(round(steps)))
        self.control_interval_s = self.steps_per_action * self.scene.dt_s
        self._bounds = self._key_bounds(self.scene, self.action_keys)
        self.experiment = None

    # Action bounds: the scene schema's ranges of the drive keys (animat.keys()).
    @property
    def action_low(self):
        return self._bounds[0].copy()

    @property
    def action_high(self):
        return self._bounds[1].copy()

    @staticmethod
    def _key_bounds(scene, names):
        ranges = {k["key"]: k["range"] for k in keys(scene)}
        lo, hi = zip(*(ranges[k].strip("[]()").split(",") for k in names))
        return np.array([float(x) for x in lo]), np.array([float(x) for x in hi])

    def reset(self, seed=None, options=None):
        """Starts a new episode (the scene's initial state; the model is deterministic, so `seed`
        is accepted for the API and not used)."""
        self.experiment = Experiment(self.scene, duration=self._duration, backend=self._backend)
        return self._observation(), self._info()

    def step(self, action):
        e = self.experiment
        if e is None:
            raise RuntimeError("call reset() first")
        action = np.asarray(action, dtype=float)
        if action.shape != (len(self.action_names),):
            raise ValueError("the action is %s, shape (%d,)" % (", ".join(self.action_names), len(self.action_names)))
        action = np.clip(action, *self._bounds)
        e.set_drive(**self._drive(action))
        com = self.centre_of_mass()
        heading = e.link_poses[0, 2]
        e.step(self.steps_per_action)
        if self._reward is not None:
            reward = float(self._reward(self, com))
        else:
            d = self.centre_of_mass() - com
            reward = float((d[0] * math.cos(heading) + d[1] * math.sin(heading)) / self.control_interval_s)
        terminated = e.diverged
        truncated = not terminated and e.done
        return self._observation(), reward, terminated, truncated, self._info()

    def centre_of_mass(self):
        """The body's centre of mass, (x_m, y_m)."""
        e = self.experiment
        m = e.link_masses
        return (m[:, None] * e.link_poses[:, :2]).sum(axis=0) / m.sum()

    def _observation(self):
        e = self.experiment
        n = e.trunk_joints
        head = e.link_poses[0]
        v = e.link_velocities[0]
        c, s = math.cos(head[2]), math.sin(head[2])
        own = [c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]]
        return np.concatenate([e.joint_angles[:n], e.joint_rates[:n], own])

    def _info(self):
        e = self.experiment
        return {"time_s": e.time_s, "diverged": e.diverged, "divergence_reason": e.divergence_reason}


class LampreyEnv(_LocomotionEnv):
    """The lamprey swimming (default scene: scenes/lamprey_swim.toml). Action: [global, extra, asymmetry]."""

    action_names = ("global", "extra", "asymmetry")
    action_keys = ("drive.global", "drive.extra", "drive.asymmetry")
    default_scene = "lamprey_swim.toml"

    def _drive(self, a):
        return {"global_": a[0], "extra": a[1], "asymmetry": a[2]}


class SalamanderEnv(_LocomotionEnv):
    """The salamander (default scene: scenes/salamander_walk.toml). Action: [global, walking, asymmetry]."""

    action_names = ("global", "walking", "asymmetry")
    action_keys = ("drive.global", "drive.walking", "drive.asymmetry")
    default_scene = "salamander_walk.toml"

    def _drive(self, a):
        return {"global_": a[0], "walking": a[1], "asymmetry": a[2]}
