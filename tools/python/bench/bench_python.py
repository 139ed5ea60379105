"""The cost of the Python layer (docs/performance.md, "The Python module").

1. A lamprey run (scenes/lamprey_swim.toml, 10 s) from Python (animat.simulate, trace kept in
   memory) against the same run from the command line (`animat simulate`, trace.csv and
   metrics.json written), timed as interleaved pairs so that both see the same machine load.
   The command's time is the process's wall time (start-up included); Python's is the call's.
2. Stepping from Python one step per call (Experiment.step()) against one call for the whole run
   (Experiment.step(n)): the difference per step is the per-call overhead.

    PYTHONPATH=build/tools/python /usr/bin/python3 tools/python/bench/bench_python.py \
        --animat build/tools/animat --pairs 5
"""
import argparse
import os
import statistics
import subprocess
import tempfile
import time

import animat


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--animat", required=True, help="the animat executable")
    p.add_argument("--pairs", type=int, default=5)
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--step-duration", type=float, default=2.0, help="simulated s of the stepping test")
    a = p.parse_args()
    path = os.path.join(animat.scenes_dir(), "lamprey_swim.toml")
    scene = animat.Scene.load(path)

    cli, py = [], []
    with tempfile.TemporaryDirectory() as d:
        cmd = [a.animat, "simulate", "--scene", path, "--duration", repr(a.duration), "--out", d]
        for i in range(a.pairs):
            # Alternate which goes first, so neither always runs on a warmer cache.
            pair = [("cli", lambda: subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)),
                    ("py", lambda: animat.simulate(scene, duration=a.duration))]
            for name, f in (pair if i % 2 == 0 else pair[::-1]):
                (cli if name == "cli" else py).append(timed(f))
    ratios = [q / c for q, c in zip(py, cli)]
    print("lamprey %g s run, %d interleaved pairs" % (a.duration, a.pairs))
    print("  command line: median %.3f s (min %.3f)" % (statistics.median(cli), min(cli)))
    print("  Python:       median %.3f s (min %.3f)" % (statistics.median(py), min(py)))
    print("  Python / command: median %.4f, per pair %s" % (statistics.median(ratios),
                                                          " ".join("%.3f" % r for r in ratios)))

    one, chunk = [], []
    for i in range(a.pairs):
        e = animat.Experiment(scene, duration=a.step_duration)
        n = e.total_steps
        chunk.append(timed(lambda: e.step(n)) / n)
        e = animat.Experiment(scene, duration=a.step_duration)

        def singly():
            while e.step():
                pass
        one.append(timed(singly) / n)
    over = [(s - c) * 1e6 for s, c in zip(one, chunk)]
    print("stepping, %d steps of dt = %g s" % (n, scene.dt_s))
    print("  one call for the run: median %.2f us/step" % (statistics.median(chunk) * 1e6))
    print("  one call per step:    median %.2f us/step" % (statistics.median(one) * 1e6))
    print("  per-call overhead:    median %.2f us (per pair %s)" % (statistics.median(over),
                                                                  " ".join("%.2f" % o for o in over)))


if __name__ == "__main__":
    main()
