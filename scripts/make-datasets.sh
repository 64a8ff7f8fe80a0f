#!/usr/bin/env bash
# Regenerates the bundled simulated datasets in datasets/ from their scenarios
# (same seed, same bytes). Needs a build in build/ (scripts/demo.sh makes one).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bin=build/bin
for name in corridor box round; do
  "$bin/activecal_simulate" --scenario="datasets/scenarios/$name.yaml" --out="datasets/$name" --seed=1
done
# The corridor as images (rendered from the same truth: blur 0.8 px, sensor
# noise 2 grey levels), for the demo's image pipeline and report.
rm -rf datasets/corridor_images
"$bin/activecal_simulate" --scenario=datasets/scenarios/corridor.yaml --out=datasets/corridor_images --seed=1 --render
