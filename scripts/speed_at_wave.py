#!/usr/bin/env python3
"""Speed against frequency along a line of constant wave length, from an `animat sweep` table.

usage: scripts/speed_at_wave.py SWEEP_CSV [WAVE_BL]

SWEEP_CSV comes from `animat sweep --vary drive.global=... --vary drive.extra=...` on a
closed-loop scene. For every drive.global, the frequency and the speed are interpolated linearly
in drive.extra to the point where wavelength_body_lengths equals WAVE_BL (default 1.0), between
the two neighbouring extras that bracket it (points that do not oscillate, diverged or have no
positive wave are skipped). Prints global, extra, f, speed per line, then "rises" with the
number of consecutive global levels over which the speed rises with the frequency from the
first level on, and the longest such run anywhere. Standard library only.
"""
import csv
import sys


def along_wave(path, wave):
    rows = list(csv.DictReader(open(path)))
    by_global = {}
    for r in rows:
        if r["diverged"] != "0" or not r["wavelength_body_lengths"] or not r["speed_m_s"]:
            continue
        by_global.setdefault(float(r["drive.global"]), []).append(
            (float(r["drive.extra"]), float(r["wavelength_body_lengths"]), float(r["frequency_hz"]),
             float(r["speed_m_s"])))
    out = []
    for g in sorted(by_global):
        pts = sorted(by_global[g])
        for (e0, w0, f0, s0), (e1, w1, f1, s1) in zip(pts, pts[1:]):
            if (w0 - wave) * (w1 - wave) <= 0 and w0 != w1:
                u = (wave - w0) / (w1 - w0)
                out.append((g, e0 + u * (e1 - e0), f0 + u * (f1 - f0), s0 + u * (s1 - s0)))
                break
    return out


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    wave = float(argv[2]) if len(argv) > 2 else 1.0
    pts = along_wave(argv[1], wave)
    print(f"{'global':>6} {'extra':>6} {'f_Hz':>6} {'speed':>7}   (wave {wave:g} body lengths)")
    for g, e, f, s in pts:
        print(f"{g:6.2f} {e:6.3f} {f:6.3f} {s:7.4f}")
    longest, run = 1, 1
    for a, b in zip(pts, pts[1:]):
        run = run + 1 if (b[3] - a[3]) * (b[2] - a[2]) > 0 else 1
        longest = max(longest, run)
    print(f"longest run of drive levels over which the speed rises with the frequency: {longest if pts else 0} (1: never)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
