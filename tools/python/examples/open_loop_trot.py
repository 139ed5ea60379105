"""An open-loop trot on the ground: does the salamander keep its heading? A map over stride frequency and friction.

The network is bypassed (`Experiment.override_motor`): every limb's flexor and extensor MNs follow
a half-wave sine, fore-left with hind-right and the other diagonal half a cycle later (peak 0.4),
and the trunk MNs stay silent. That activity is mirror symmetric (its mirror image is the same trot
half a cycle on), and so is the body, so any steady turning is the body's own dynamics. Printed:
the change of the trunk's mass-weighted heading from 4 s to 12 s of a 12 s walk, rad, per stride
frequency (rows) and ground friction mu (columns). Run it:

    PYTHONPATH=build/tools/python /usr/bin/python3 tools/python/examples/open_loop_trot.py
"""
import argparse
import math
import os

import numpy as np

import animat

# The checkout's walking scene, wherever this is run from.
WALK_SCENE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "scenes", "salamander_walk.toml")

def trot_command(exp, t_s, hz, peak):
    """Left (flexor) and right (extensor) MN outputs per Body joint: trunk joints, then the limbs."""
    joints = exp.joint_angles.shape[0]
    left, right = np.zeros(joints), np.zeros(joints)
    for limb in range(4):  # fore-left, fore-right, hind-left, hind-right
        diagonal = limb in (0, 3)
        s = math.sin(2.0 * math.pi * hz * t_s + (0.0 if diagonal else math.pi) + 0.3)
        left[exp.trunk_joints + limb] = peak * max(0.0, s)
        right[exp.trunk_joints + limb] = peak * max(0.0, -s)
    return left, right


def trunk_heading(exp):
    n = exp.trunk_joints + 1  # trunk links
    m = exp.link_masses[:n]
    return float(np.dot(m, exp.link_poses[:n, 2]) / m.sum())


def heading_change(hz, mu, peak=0.4, scene=WALK_SCENE, backend="reference", overrides=()):
    s = animat.Scene.load(scene, set=list(overrides) + ["medium.ground.mu=%g" % mu, "simulation.duration_s=12",
                                                        "analysis.settle_s=1", "mechanics.backend=" + backend])
    exp = animat.Experiment(s)
    at_4s = None
    while not exp.done:
        if at_4s is None and exp.time_s >= 4.0 - 1e-9:
            at_4s = trunk_heading(exp)
        exp.override_motor(*trot_command(exp, exp.time_s, hz, peak))
        if not exp.step():
            break
    if exp.diverged:
        raise RuntimeError(exp.divergence_reason)
    return trunk_heading(exp) - at_4s


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frequencies", default="1,1.5,2,2.5,3,3.5,4,5", help="stride frequencies, Hz")
    p.add_argument("--frictions", default="0.2,0.3,0.4,0.5", help="medium.ground.mu values")
    p.add_argument("--peak", type=float, default=0.4, help="MN output at the top of a limb's burst, 0-1")
    p.add_argument("--backend", default="reference", choices=["reference", "ode"])
    p.add_argument("--scene", default=WALK_SCENE, help="the salamander scene (default scenes/salamander_walk.toml)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a scene override, e.g. muscle.trunk.gamma=50 (repeatable)")
    a = p.parse_args()
    frictions = [float(x) for x in a.frictions.split(",")]
    print("stride Hz \\ mu " + "".join("%8.2f" % mu for mu in frictions))
    for hz in (float(x) for x in a.frequencies.split(",")):
        print("%14.2f " % hz + "".join("%8.2f" % heading_change(hz, mu, a.peak, a.scene, a.backend, a.set) for mu in frictions))


if __name__ == "__main__":
    main()
