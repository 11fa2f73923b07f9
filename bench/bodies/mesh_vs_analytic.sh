#!/usr/bin/env bash
# A run with two 10^4-triangle mesh rods against the same run with analytic boxes, per
# particle-step (stepping only: summary.json's particle_steps_per_second, which leaves out the
# bed loading and the mesh's index), in pairs run back to back.
# Usage: bench/bodies/mesh_vs_analytic.sh [THREADS] [PAIRS]   (from the repository root, after
# scripts/setup.sh; the bed of examples/quick.toml is prepared and cached on the first run)
set -euo pipefail
threads=${1:-2}
pairs=${2:-2}
bin=build/apps/intrude/intrude
work=$(mktemp -d)
/usr/bin/python3 scripts/make_rod_meshes.py "$work" --divisions 29 --facets 16  # 10,092 triangles
sed -e "s|meshes/square_rod.stl|$work/square_rod.stl|" -e "s|^cache_dir.*|cache_dir = \"$PWD/runs/bed-cache\"|" \
  examples/intruders/two_rods_mesh_square.toml > "$work/mesh.toml"
for r in $(seq "$pairs"); do
  for c in analytic mesh; do
    cfg=examples/intruders/two_rods_as_boxes.toml
    [ "$c" = mesh ] && cfg=$work/mesh.toml
    OMP_WAIT_POLICY=PASSIVE "$bin" run "$cfg" --set run.threads="$threads" \
      --set output.snapshots=false --out "$work/$c-$r" --quiet > /dev/null
    /usr/bin/python3 -c "import json; s = json.load(open('$work/$c-$r/summary.json')); \
print('$c pair $r: %.4g particle-steps/s' % s['particle_steps_per_second'])"
  done
done
rm -rf "$work"
