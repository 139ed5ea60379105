#!/usr/bin/env bash
# The main job on built-in defaults: what `tools/scripts/animat demo` runs after building.
# Writes everything under out/ (or $ANIMAT_OUT) and prints the headline figures.
set -euo pipefail
build=$1
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
out=${ANIMAT_OUT:-$root/out}
animat="$build/tools/animat"
mkdir -p "$out"

echo "== Ekeberg segment (neural only)"
"$animat" simulate --scene "$root/scenes/ekeberg_segment.toml" --out "$out/segment"
echo "== Ekeberg chain, 100 segments, extra rostral drive (neural only)"
"$animat" simulate --scene "$root/scenes/ekeberg_chain.toml" --out "$out/chain"

# One top-level value of a metrics.json (written by animat with one key per line).
metric() { sed -n "s/^  \"$2\": \(.*\),\{0,1\}$/\1/p" "$1/metrics.json" | sed 's/,$//' | head -n 1; }

echo
echo "== Headline figures (docs/reproduction.md expects ~3.2 Hz for the segment at drive 0.4, and"
echo "   ~3.8 Hz with a lag of ~0.76 % of a cycle per segment for the chain with +0.3 rostral drive)"
printf '%-10s %-12s %-13s %-9s %s\n' run oscillating frequency_Hz lr_phase "lag_%_cycle/segment"
for run in segment chain; do
  d="$out/$run"
  lag=$(metric "$d" phase_lag_per_segment)
  printf '%-10s %-12s %-13.3f %-9.3f %s\n' "$run" "$(metric "$d" oscillating)" "$(metric "$d" frequency_hz)" \
    "$(metric "$d" lr_phase)" "$( [[ $run == segment ]] && echo "-" || awk -v l="$lag" 'BEGIN{printf "%.3f", 100*l}')"
done

echo
echo "== Lamprey swimming: Ekeberg's chain driving the 10-link body in water (ODE), with its strip"
"$animat" simulate --scene "$root/scenes/lamprey_swim.toml" --out "$out/swim" --render
echo "== The same on the hand-written reference mechanics"
"$animat" simulate --scene "$root/scenes/lamprey_swim.toml" --backend reference --out "$out/swim_reference" | grep -E "speed|frequency|wavelength"
echo "== ODE against the reference mechanics"
"$animat" compare --scene "$root/scenes/lamprey_swim.toml" --out "$out/compare"
echo "== Plots"
"$animat" plot --trace "$out/swim/trace.csv" --kind activity --segments 9,49,89 --start 5 --end 7 --out "$out/swim/activity.png"
"$animat" plot --trace "$out/swim/trace.csv" --kind joints --joints 0,4,8 --start 5 --end 7 --out "$out/swim/joints.png"
"$animat" plot --trace "$out/swim/trace.csv" --kind heatmap --start 5 --end 7 --out "$out/swim/heatmap.png"

echo
echo "== The salamander: one controller walks (walking CPG excited, on ground) and swims (swimming"
echo "   CPG excited, limb flexors held, in water). The walker is the evolved trot shipped in"
echo "   scenes/genomes/walker.toml (docs/evolution.md section 4; docs/reproduction.md, Walking: Table 1)."
"$animat" simulate --scene "$root/scenes/genomes/walker.toml" --set simulation.duration_s=8 --set analysis.settle_s=1 \
  --out "$out/salamander_walk" | grep -E "speed|heading"
"$animat" simulate --scene "$root/scenes/genomes/walker_swim.toml" --out "$out/salamander_swim" | grep -E "speed|heading"
"$animat" render --trace "$out/salamander_walk/trace.csv" --trace "$out/salamander_swim/trace.csv" --frames 6 --start 3 \
  --out "$out/salamander_strips.png"
"$animat" plot --trace "$out/salamander_walk/trace.csv" --kind gait --start 4 --end 6 --width 1200 \
  --title "Gait diagram of the walk: stance phases (bars: foot on the ground)" --out "$out/salamander_gait.png"
"$animat" plot --stack "$out/salamander_strips.png" --stack "$out/salamander_gait.png" --out "$out/salamander.png"
echo "Outputs in $out (swimming strip: $out/swim/strip.png; salamander figure: $out/salamander.png)"
