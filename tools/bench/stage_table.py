#!/usr/bin/env python3
"""The Markdown table of docs/performance.md ("Lanes") from a results file of
`animat_bench --benchmark_filter=BM_StageLanes --stage_results=FILE`: evaluations per CPU second
per stage, batch, backend and lane width, each with the one-at-a-time figure and the ratio of the
same run."""
import json
import sys


def main(path):
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    if data.get("format") != "animat.stage-rates" or data.get("version") != 1:
        sys.exit(f"{path}: not an animat.stage-rates file of version 1")
    m = data["machine"]
    print(f"Machine: {m['cpu']}, {m['cpus']} CPUs, update kernel {m['update_kernel']}, "
          f"load average {m['load_average']} at the end of the run.")
    print()
    print("| stage | batch | backend | lanes | evaluations / CPU s | --lanes 1, same run | ratio |")
    print("|---|---|---|---|---|---|---|")
    for r in sorted(data["rates"], key=lambda r: (r["stage"], r["batch"], r["backend"], r["lanes"])):
        print(f"| {r['stage']} | {r['batch']} | {r['backend']} | {r['lanes']} | {r['evals_per_cpu_s']:.0f} | "
              f"{r['evals_per_cpu_s_lanes1']:.0f} | **{r['ratio_to_lanes1']:.2f}** |")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: stage_table.py RESULTS.json")
    main(sys.argv[1])
