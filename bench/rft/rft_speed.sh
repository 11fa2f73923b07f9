#!/usr/bin/env bash
# Wall time of RFT predictions over whole trajectories (summary.json's wall_time_s, the
# prediction only): the paper's rods as analytic boxes and as two 10^4-triangle STL meshes
# pushed 5 cm down (1011 evaluations each), and the C-shaped leg (STL) turned through the bed
# for 0.63 s (6300 evaluations, elements split to 3 mm and to 1.5 mm).
# Usage: bench/rft/rft_speed.sh [REPEATS]   (from the repository root, after scripts/setup.sh)
set -euo pipefail
repeats=${1:-3}
bin=build/apps/intrude/intrude
work=$(mktemp -d)
/usr/bin/python3 scripts/make_rod_meshes.py "$work" --divisions 29 --facets 16 > /dev/null
sed -e "s|meshes/square_rod.stl|$work/square_rod.stl|" \
  examples/intruders/two_rods_mesh_square.toml > "$work/mesh.toml"
cp -r examples/intruders/meshes "$work/" 2> /dev/null || true
run() {  # label config [--set ...]
  local label=$1 cfg=$2
  shift 2
  for r in $(seq "$repeats"); do
    "$bin" rft "$cfg" --set rft.zeta=1.96e5 --set rft.surface_height=0.0856 "$@" \
      --out "$work/$label-$r" --quiet
    /usr/bin/python3 -c "import json; s = json.load(open('$work/$label-$r/summary.json')); \
print('%-22s %6d steps, up to %6d elements: %.3f s' % ('$label', s['steps'], \
s['max_elements'], s['wall_time_s']))"
  done
}
run boxes examples/intruders/two_rods_as_boxes.toml
run mesh-10k "$work/mesh.toml"
run c-leg examples/intruders/c_leg.toml
run c-leg-fine examples/intruders/c_leg.toml --set rft.element_size=0.0015
rm -rf "$work"
