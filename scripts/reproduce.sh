#!/usr/bin/env bash
# Runs the reduced-scale reproductions of Pravin et al. 2021 one after another (each resumable:
# run the script again after an interruption), then analyses and plots them.
#   scripts/reproduce.sh [fig2c_reduced flow_reduced fig3_reduced friction_reduced ...]
#   (default: these four). Cases shared between sweeps (Fig. 3's cylinders are Fig. 2c's cases)
#   run once: each sweep reuses the finished cases of the sweeps before it (--reuse).
# Results in runs/<sweep>/ (sweep.csv, sweep.json, figures/, cases/*/analysis/).
set -euo pipefail
cd "$(dirname "$0")/.."
intrude=${INTRUDE:-build/apps/intrude/intrude}
[ -x "$intrude" ] || scripts/setup.sh
sweeps=("$@")
[ ${#sweeps[@]} -gt 0 ] || sweeps=(fig2c_reduced flow_reduced fig3_reduced friction_reduced)
reuse=()
for s in "${sweeps[@]}"; do
  echo "== $s" >&2
  "$intrude" sweep "examples/paper/$s.toml" --out "runs/$s" "${reuse[@]}"
  reuse+=(--reuse "runs/$s")
  "$intrude" analyze "runs/$s" --quiet
  /usr/bin/python3 scripts/plot_sweep.py "runs/$s"
  /usr/bin/python3 scripts/plot_analysis.py "runs/$s"
done
