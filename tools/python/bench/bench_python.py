"""The cost of the Python layer (docs/performance.md, "The Python module").

1. A lamprey run (scenes/lamprey_swim.toml, 10 s) from the command line (`animat simulate`:
   trace.csv and metrics.json written) and from Python, timed as interleaved pairs (the order
   alternating) so that both see the same machine load:
     - "python, files": animat.simulate, then the trace and metrics written as the command
       writes them (Run.write_trace, metrics.json): the command's work;
     - "python, memory": animat.simulate alone, the trace kept in memory.
   For the command, its wall time, the wall time of `animat --help` (process start-up: loading
   the command's shared libraries, OSMesa's among them) and its CPU time (user + system, from
   the kernel) are taken; for Python the call's wall time and the process's CPU time over it.
2. Stepping from Python one step per call (Experiment.step()) against one call for the whole run
   (Experiment.step(n)): the difference per step is the per-call overhead.

    PYTHONPATH=build/tools/python /usr/bin/python3 tools/python/bench/bench_python.py \
        --animat build/tools/animat --pairs 15
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

import animat


def wall_and_cpu(f):
    w, c = time.perf_counter(), time.process_time()
    f()
    return time.perf_counter() - w, time.process_time() - c


def child(cmd):
    """Wall and CPU (user + system) time of a child process."""
    w = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        raise RuntimeError("%s exited with %d" % (cmd[0], p.returncode))
    return time.perf_counter() - w, usage.ru_utime + usage.ru_stime


def median(xs):
    return statistics.median(xs)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--animat", required=True, help="the animat executable")
    p.add_argument("--pairs", type=int, default=15)
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--step-duration", type=float, default=2.0, help="simulated s of the stepping test")
    a = p.parse_args()
    path = os.path.join(animat.scenes_dir(), "lamprey_swim.toml")
    scene = animat.Scene.load(path)

    t = {k: [] for k in ("cli", "start", "files", "memory")}
    cpu = {k: [] for k in ("cli", "start", "files", "memory")}
    with tempfile.TemporaryDirectory() as d:
        cmd = [a.animat, "simulate", "--scene", path, "--duration", repr(a.duration), "--out", d]

        def files():
            run = animat.simulate(scene, duration=a.duration)
            run.write_trace(os.path.join(d, "py_trace.csv"))
            with open(os.path.join(d, "py_metrics.json"), "w") as f:
                json.dump(run.metrics, f, indent=2)

        jobs = [("cli", lambda: child(cmd)), ("start", lambda: child([a.animat, "--help"])),
                ("files", lambda: wall_and_cpu(files)),
                ("memory", lambda: wall_and_cpu(lambda: animat.simulate(scene, duration=a.duration)))]
        for i in range(a.pairs):
            for name, f in (jobs if i % 2 == 0 else jobs[::-1]):
                w, c = f()
                t[name].append(w)
                cpu[name].append(c)
    print("lamprey %g s run, %d interleaved rounds (median, in s)" % (a.duration, a.pairs))
    print("  command line:       wall %.3f, CPU %.3f; start-up alone (--help): wall %.3f, CPU %.3f" %
          (median(t["cli"]), median(cpu["cli"]), median(t["start"]), median(cpu["start"])))
    print("  python, files:      wall %.3f, CPU %.3f" % (median(t["files"]), median(cpu["files"])))
    print("  python, memory:     wall %.3f, CPU %.3f" % (median(t["memory"]), median(cpu["memory"])))
    run_wall = [c - s for c, s in zip(t["cli"], t["start"])]
    print("  python files / (command - start-up), wall: median %.3f, per round %s" % (
        median([f / r for f, r in zip(t["files"], run_wall)]),
        " ".join("%.3f" % (f / r) for f, r in zip(t["files"], run_wall))))
    run_cpu = [c - s for c, s in zip(cpu["cli"], cpu["start"])]
    print("  python files / (command - start-up), CPU: median %.3f, per round %s" % (
        median([f / r for f, r in zip(cpu["files"], run_cpu)]),
        " ".join("%.3f" % (f / r) for f, r in zip(cpu["files"], run_cpu))))

    step_scene = scene.with_({"analysis.settle_s": a.step_duration / 2})
    one, chunk = [], []
    for i in range(a.pairs):
        e = animat.Experiment(step_scene, duration=a.step_duration)
        n = e.total_steps
        chunk.append(wall_and_cpu(lambda: e.step(n))[0] / n)
        e = animat.Experiment(step_scene, duration=a.step_duration)

        def singly():
            while e.step():
                pass
        one.append(wall_and_cpu(singly)[0] / n)
    over = [(s - c) * 1e6 for s, c in zip(one, chunk)]
    print("stepping, %d steps of dt = %g s" % (n, scene.dt_s))
    print("  one call for the run: median %.2f us/step" % (median(chunk) * 1e6))
    print("  one call per step:    median %.2f us/step" % (median(one) * 1e6))
    print("  per-call overhead:    median %.2f us (per round %s)" % (median(over), " ".join("%.2f" % o for o in over)))


if __name__ == "__main__":
    main()
