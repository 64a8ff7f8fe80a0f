#!/usr/bin/env bash
# The main job on the bundled corridor dataset: installs the dependencies,
# builds activecal (Release, -j2), checks the bundled dataset, calibrates it
# (closed form, then the joint refinement), prints the paper's Table 1 on the
# simulated corridor, then calibrates the bundled rendered corridor image set
# (detection, refinement, report) and prints where the report is.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"${ACTIVECAL_JOBS:-2}"
bin=build/bin
out="${ACTIVECAL_DEMO_OUT:-out/demo}"
mkdir -p "$out"

echo "== 1. a fresh simulation of the paper's corridor scenario (seed 1)"
"$bin/activecal_simulate" --scenario=datasets/scenarios/corridor.yaml --out="$out/corridor_sim" --seed=1
echo "== 2. the bundled corridor dataset against the dataset contract"
"$bin/activecal_check" --dataset=datasets/corridor
if [ -x "$bin/activecal_calibrate" ]; then
  echo "== 3. calibrating the bundled corridor dataset (closed form, then joint refinement)"
  "$bin/activecal_calibrate" --dataset=datasets/corridor --out="$out/corridor_result.yaml"
  echo "result: $out/corridor_result.yaml"
fi
if [ -x "$bin/activecal_experiment" ]; then
  echo "== 4. the paper's Table 1 on the simulated corridor (5 trials; the flag file runs 20)"
  "$bin/activecal_experiment" --flagfile=datasets/experiments/corridor_table1.flags --trials=5 \
    --out="$out/corridor_table1" --quiet
fi
echo "== 5. the bundled corridor IMAGE set (36 rendered images): detect the landmark, calibrate, report"
"$bin/activecal_check" --dataset=datasets/corridor_images
"$bin/activecal_calibrate" --dataset=datasets/corridor_images --sigma_px=0.05 \
  --out="$out/corridor_images/result.yaml" --report="$out/corridor_images/report"
echo
echo "demo outputs are under $out"
echo "the report (open in any browser): $out/corridor_images/report/report.html"
