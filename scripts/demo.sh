#!/usr/bin/env bash
# The main job on built-in defaults: what `scripts/animat demo` runs after building.
# Writes everything under out/ (or $ANIMAT_OUT) and prints the headline figures.
set -euo pipefail
build=$1
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${ANIMAT_OUT:-$root/out}
animat="$build/tools/animat"
mkdir -p "$out"

echo "== Ekeberg segment (neural only)"
"$animat" simulate --scene "$root/scenes/ekeberg_segment.toml" --out "$out/segment"
echo "== Ekeberg chain, 100 segments, extra rostral drive (neural only)"
"$animat" simulate --scene "$root/scenes/ekeberg_chain.toml" --out "$out/chain"
echo "Outputs in $out"
