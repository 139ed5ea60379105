"""animat from Python: scenes, runs, stepping, the stage problems and the renderer.

The work is done by the same C++ libraries as the ``animat`` command (the compiled part is
``animat._animat``); this file adds the trace's named arrays, strips and plots of a run, and the
Gymnasium-style environments (``animat.env``). docs/python.md is the guide.
"""
import os as _os
import tempfile as _tempfile

import numpy as _np

from ._animat import (  # noqa: F401  (the public API)
    Experiment,
    OutputError,
    Run,
    Scene,
    SceneError,
    Stage,
    TraceError,
    compare,
    keys,
    read_genome,
    scenes_dir,
    stage_names,
    sweep,
)
from . import _animat

__all__ = [
    "Experiment", "OutputError", "Run", "Scene", "SceneError", "Stage", "TraceError", "compare", "keys",
    "read_genome", "scenes_dir", "stage_names", "sweep", "simulate", "render_strip", "strip_image", "plot", "plot_image",
    "read_png", "evolve", "LampreyEnv", "SalamanderEnv",
]


def simulate(scene, duration=None, backend=None, *, trace=True, max_steps=1e7):
    """Runs a scene as ``animat simulate`` does and returns a Run.

    ``scene`` is an animat.Scene or a scene file's path. ``duration`` (s) and ``backend``
    ("ode" or "reference") override simulation.duration_s and mechanics.backend, as the command's
    --duration and --backend do. ``run.metrics`` is metrics.json as a dict; the trace is
    ``run.data`` (trace.csv's columns, ``run.columns``) and the named arrays below. With
    trace=False only the metrics are kept. The GIL is released while the run steps.
    """
    if not isinstance(scene, Scene):
        scene = Scene.load(scene)
    return _animat._simulate(scene, duration=duration, backend=backend, max_steps=max_steps, trace=trace)


# --- the trace's columns by what they hold (docs/trace-format.md) -------------------------------

def _columns_starting(run, prefix):
    return [i for i, c in enumerate(run.columns) if c.startswith(prefix)]


def _time(run):
    return run.data[:, 0]


def _mn(run):
    """MN outputs, shape (samples, pairs, 2): [..., 0] left, [..., 1] right."""
    left = _columns_starting(run, "mn_left_")
    right = _columns_starting(run, "mn_right_")
    return _np.stack([run.data[:, left], run.data[:, right]], axis=2)


def _link_poses(run):
    """Link centre and heading, shape (samples, links, 3): x_m, y_m, theta_rad; head first."""
    cols = [i for i, c in enumerate(run.columns) if c.startswith("link") and not c.startswith("limb")]
    return run.data[:, cols].reshape(run.data.shape[0], -1, 3)


def _joint_angles(run):
    """Trunk joint angles, rad, shape (samples, joints)."""
    return run.data[:, _columns_starting(run, "joint")]


def _stance(run):
    """Per limb, whether its foot is on the ground, shape (samples, limbs), bool."""
    return run.data[:, _columns_starting(run, "limb")] != 0.0


Run.time = property(_time, doc="Sample times, s.")
Run.mn = property(_mn, doc=_mn.__doc__)
Run.link_poses = property(_link_poses, doc=_link_poses.__doc__)
Run.joint_angles = property(_joint_angles, doc=_joint_angles.__doc__)
Run.stance = property(_stance, doc=_stance.__doc__)


# --- pictures -------------------------------------------------------------------------------------

def _with_traces(runs, use):
    runs = runs if isinstance(runs, (list, tuple)) else [runs]
    with _tempfile.TemporaryDirectory(prefix="animat-") as d:
        paths = []
        for i, r in enumerate(runs):
            p = _os.path.join(d, "trace%d.csv" % i)
            r.write_trace(p)
            paths.append(p)
        return use(paths, d)


def _require_render():
    if not _animat._has_render:
        raise RuntimeError("this animat module was built without the renderer (tools/render)")


def render_strip(runs, png, *, width_px=1200, height_px=0, every_s=0.0, frames=0, start_s=0.0,
                 end_s=float("inf"), layout="stack"):
    """Draws the snapshot strip of a Run (or a figure of several, the first on top) into ``png``,
    as ``animat render`` does (docs/rendering.md)."""
    _require_render()
    _with_traces(runs, lambda paths, d: _animat._render_strip_file(
        paths, _os.fspath(png), width_px, height_px, every_s, frames, start_s, end_s, layout))


def strip_image(runs, *, width_px=1200, height_px=0, every_s=0.0, frames=0, start_s=0.0,
                end_s=float("inf"), layout="stack"):
    """The snapshot strip as a numpy array (height, width, 3) of uint8, for a notebook."""
    _require_render()
    return _with_traces(runs, lambda paths, d: _animat._strip_image_file(
        paths, width_px, height_px, every_s, frames, start_s, end_s, layout))


def plot(run, kind, out, *, width_px=900, height_px=0, start_s=0.0, end_s=float("inf"), segments=(),
         title=""):
    """A trace plot of a Run into ``out`` (PNG or SVG by its extension), as ``animat plot``:
    kind is "activity", "heatmap", "joints" or "gait"."""
    _require_render()
    _with_traces(run, lambda paths, d: _animat._plot_trace_file(
        paths[0], kind, _os.fspath(out), width_px, height_px, start_s, end_s, list(segments), title))


def plot_image(run, kind, **options):
    """The plot as a numpy array (height, width, 3) of uint8."""
    _require_render()
    with _tempfile.TemporaryDirectory(prefix="animat-") as d:
        out = _os.path.join(d, "plot.png")
        plot(run, kind, out, **options)
        return _animat.read_png(out)


def read_png(path):
    """A PNG file as a numpy array (height, width, 3) of uint8."""
    _require_render()
    return _animat.read_png(_os.fspath(path))


def evolve(stage=None, *, seed, out, from_=None, scene=None, set=None, backend=None, runs=1, generations=None,
           population=None, children=None, p_xover=None, p_mut=None, mutation_range=None, threads=1,
           resume=False, render=True):
    """``animat evolve`` with the same options (docs/evolution.md, "Batch jobs"): runs seeds
    seed .. seed + runs - 1 of the GA on a stage into OUT/run_<seed>/ (log.jsonl, best.json, the
    checkpoint, fitness.png and best_strip.png), resumable with resume=True. backend: "ode" or "reference" (None: the
    stage's default). Options left None
    take the stage's defaults (Stage.ga_defaults). Returns {seed: best.json as read_genome gives
    it}. Ctrl-C stops it between evaluations with the checkpoints intact (KeyboardInterrupt)."""
    status = _animat._evolve(stage=stage, from_=None if from_ is None else _os.fspath(from_),
                             scene=None if scene is None else _os.fspath(scene), set=set, backend=backend, seed=seed,
                             runs=runs,
                             generations=generations, population=population, children=children, p_xover=p_xover,
                             p_mut=p_mut, mutation_range=mutation_range, threads=threads, out=_os.fspath(out),
                             resume=resume, render=render)
    if status != 0:
        raise RuntimeError("animat evolve stopped with status %d" % status)
    return {s: read_genome(_os.path.join(_os.fspath(out), "run_%d" % s, "best.json")) for s in range(seed, seed + runs)}


from .env import LampreyEnv, SalamanderEnv  # noqa: E402
