#!/usr/bin/env python3
"""The CPG's MN burst shape at the body's joints, from `animat simulate` outputs.

usage: scripts/mn_shape.py RUN_DIR [RUN_DIR ...]

Each RUN_DIR holds trace.csv and metrics.json of a closed-loop run (docs/trace-format.md). Over
t >= analysis.settle_s, for the MN segment of every trunk joint (segment 10 j + 9, 0-based, the
wiring of docs/model-mechanics.md), it measures the left and right MN outputs and prints the mean
over the joints of:
  peak      largest MN output
  duty      fraction of the time an MN output is above 0 (> 1e-9)
  mean      mean MN output
  fund      amplitude of the fundamental of M_L - M_R at metrics.json's frequency_hz
  sum       mean of M_L + M_R (enters the stiffness beta (M_L + M_R + gamma))
  peak_phi  largest |joint angle|, rad (over all joints, not the mean)
For comparison, the prescribed wave of `animat response --amplitude A` has peak A, duty 0.5,
mean A/pi, fund A, sum 2A/pi. Standard library only.
"""
import csv
import json
import math
import sys


def shape(run_dir):
    with open(f"{run_dir}/metrics.json") as f:
        m = json.load(f)
    settle = m["analysis"]["settle_s"]
    freq = m["frequency_hz"]
    rows = []
    with open(f"{run_dir}/trace.csv") as f:
        lines = (line for line in f if not line.startswith("#"))
        reader = csv.reader(lines)
        header = next(reader)
        col = {name: i for i, name in enumerate(header)}
        for r in reader:
            if float(r[0]) + 1e-12 >= settle:
                rows.append([float(x) for x in r])
    joints = sorted(int(n[5:7]) for n in header if n.startswith("joint") and n.endswith("_rad"))
    n = len(rows)
    acc = {"peak": 0.0, "duty": 0.0, "mean": 0.0, "fund": 0.0, "sum": 0.0}
    peak_phi = 0.0
    for j in joints:
        seg = 10 * j + 9
        left = [r[col[f"mn_left_{seg:03d}"]] for r in rows]
        right = [r[col[f"mn_right_{seg:03d}"]] for r in rows]
        t = [r[0] for r in rows]
        acc["peak"] += 0.5 * (max(left) + max(right))
        acc["duty"] += 0.5 * (sum(v > 1e-9 for v in left) + sum(v > 1e-9 for v in right)) / n
        acc["mean"] += 0.5 * (sum(left) + sum(right)) / n
        acc["sum"] += (sum(left) + sum(right)) / n
        if freq:
            w = 2 * math.pi * freq
            # whole cycles only
            cycles = math.floor((t[-1] - t[0]) * freq)
            k = [i for i in range(n) if t[i] - t[0] < cycles / freq]
            c = sum((left[i] - right[i]) * math.cos(w * t[i]) for i in k) * 2 / len(k)
            s = sum((left[i] - right[i]) * math.sin(w * t[i]) for i in k) * 2 / len(k)
            acc["fund"] += math.hypot(c, s)
        phi = [abs(r[col[f"joint{j:02d}_rad"]]) for r in rows]
        peak_phi = max(peak_phi, max(phi))
    out = {k: v / len(joints) for k, v in acc.items()}
    out["peak_phi"] = peak_phi
    out["freq"] = freq
    out["drive"] = f'{m["drive"]["global"]}+{m["drive"]["extra"]}'
    out["speed"] = m.get("speed_m_s")
    out["tail_mm"] = 1000 * m["tail_amplitude_m"] if m.get("tail_amplitude_m") is not None else float("nan")
    return out


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    print(f'{"drive":>10} {"f_Hz":>6} {"peak":>6} {"duty":>6} {"mean":>6} {"fund":>6} {"sum":>6} {"peak_phi":>8} '
          f'{"tail_mm":>7} {"speed":>7}')
    for d in argv[1:]:
        o = shape(d)
        print(f'{o["drive"]:>10} {o["freq"]:6.3f} {o["peak"]:6.3f} {o["duty"]:6.3f} {o["mean"]:6.3f} {o["fund"]:6.3f} '
              f'{o["sum"]:6.3f} {o["peak_phi"]:8.3f} {o["tail_mm"]:7.2f} {o["speed"]:7.4f}')
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
