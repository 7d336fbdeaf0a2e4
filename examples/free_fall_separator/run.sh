#!/usr/bin/env bash
# The two stages: the vibrated bed charges the granules (examples/pa_pc_vibrated_bed, into
# runs/pa_pc_vibrated_bed, skipped when a completed run is there already, as after
# scripts/run-example), then they fall through the separator (runs/free_fall_separator),
# which is plotted. Extra arguments go to both runs (e.g. --threads 1). Build first:
# scripts/build tribodem.
set -euo pipefail
cd "$(dirname "$0")/../.."
charger=runs/pa_pc_vibrated_bed
separator=runs/free_fall_separator
if ! grep -q '"status": "completed"' "$charger/run.json" 2>/dev/null; then
  build/tribodem run examples/pa_pc_vibrated_bed/scenario.toml --out "$charger" --overwrite "$@"
fi
build/tribodem run examples/free_fall_separator/scenario.toml --out "$separator" --overwrite "$@"
build/tribodem plot "$separator"
echo
echo "Outputs in $separator: bins.csv (each product's grains, purity and recovery), splitter.csv,"
echo "departures.csv (every grain's landing point), landing.png, separation.png, summary.json"
echo "(\"separation\"), and particles.pvd for ParaView (the granules in flight)."
