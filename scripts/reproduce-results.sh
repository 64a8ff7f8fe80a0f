#!/usr/bin/env bash
# Every figure in docs/results.md, docs/uncertainty.md and docs/minima.md,
# with the command the page gives for it, run one after another from a built
# tree (build/; scripts/test.sh or the README's build). Each command's output
# goes to OUT/NN-name.txt and its first and last lines to the terminal.
#
#   scripts/reproduce-results.sh [OUT]        (default /tmp/activecal-results)
#
# The Monte Carlo runs use the trial counts the pages state: several hours on
# 2 cores in all. ACTIVECAL_QUICK=1 divides the trial counts by 10 (and the
# seeds stay the same), for a look in about 20 minutes. The real image sets
# are read from ../shared/datasets/real beside the checkout; without them
# those steps say so and are skipped.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:-/tmp/activecal-results}"
mkdir -p "$out"
quick="${ACTIVECAL_QUICK:-0}"
trials() { if [ "$quick" = "1" ]; then echo $(( ($1 + 9) / 10 )); else echo "$1"; fi; }
step=0
failed=0
run() {  # name, command...
  step=$((step + 1))
  local name="$1"; shift
  local log
  log="$out/$(printf '%02d' "$step")-$name.txt"
  echo "== $step. $name: $*"
  if "$@" >"$log" 2>&1; then
    head -3 "$log" | sed 's/^/   /'
    echo "   ..."
    tail -3 "$log" | sed 's/^/   /'
  else
    echo "   FAILED (exit $?), see $log"
    failed=$((failed + 1))
  fi
}
real="$root/../shared/datasets/real"

# docs/results.md
run table1 build/bin/activecal_experiment --flagfile=datasets/experiments/corridor_table1.flags \
  --trials="$(trials 20)" --out="$out/table1"
run line_solver_noise build/tests/closed_form_tests --gtest_filter='LineSolverNoise*'
run line_solver_speed build/bench/line_solver_benchmark
run conic_noise build/tests/closed_form_tests --gtest_filter='ConicNoise*'
run one_circle_per_view build/tests/refine_tests --gtest_filter='OneCirclePerView*'
run bundle_speed build/bench/bundle_benchmark
for scenario in near corridor; do
  run "convergence_$scenario" build/bin/activecal_experiment --scenario="datasets/scenarios/$scenario.yaml" \
    --trials="$(trials 200)" --noise_px=0.1,1 --methods=closed_form,refined --convergence --quiet \
    --out="$out/convergence_$scenario"
done
run irl_detector build/tests/detection_tests --gtest_filter='IrlDetector*'
run demo scripts/demo.sh
run active_calibration build/bin/activecal_experiment --flagfile=datasets/experiments/corridor_active.flags \
  --trials="$(trials 100)" --out="$out/active"
run real_sets build/tests/refine_tests --gtest_filter='RealData*'
run install_check scripts/install-check.sh build
run python_vs_program env PYTHONPATH=build/python /usr/bin/python3 tests/benchmarks/python_vs_program.py --repeats=9
run framed_boards env TMPDIR=/tmp build/bench/framed_board_benchmark
run framed_board_set build/tests/apps_tests --gtest_filter='FramedBoardSet.*'
run hostile_table build/tests/apps_tests --gtest_filter='ReliabilityTable.*'
run rosbag_import build/tests/apps_tests --gtest_filter='Rosbag*:Ros2Bag*'
run recording build/tests/recording_tests
run ros2_benchmark_bags /usr/bin/python3 tests/benchmarks/make_ros2_benchmark_bags.py /tmp/activecal_ros2_bags 15
run ros2_benchmark_bags_60 /usr/bin/python3 tests/benchmarks/make_ros2_benchmark_bags.py /tmp/activecal_ros2_bags 60
run bag_reading env ACTIVECAL_BAG_BENCH_DIR=/tmp/activecal_bags \
  ACTIVECAL_BENCH_RECORDINGS=/tmp/activecal_ros2_bags/ros2_15.db3:/tmp/activecal_ros2_bags/ros2_60.db3:/tmp/activecal_ros2_bags/ros2_15.mcap:/tmp/activecal_ros2_bags/ros2_60.mcap \
  build/bench/bag_read_benchmark
run bag_reading_python /usr/bin/python3 tests/benchmarks/rosbag_python_reference.py /tmp/activecal_bags/recording_15.bag \
  /tmp/activecal_bags/recording_60.bag /tmp/activecal_bags/recording_15_lz4.bag /tmp/activecal_bags/recording_60_lz4.bag
run fuzz_10_minutes env ACTIVECAL_FUZZ_SECONDS="$(trials 600)" scripts/fuzz.sh

# docs/uncertainty.md
run coverage_near build/bin/activecal_experiment --scenario=datasets/scenarios/near.yaml --trials="$(trials 500)" \
  --methods=refined --coverage --robot_pose_sigma_mm=0.5 --robot_pose_sigma_deg=0.05 --crlb=false --threads=1 \
  --out="$out/coverage_near"
run robot_noise build/tests/refine_tests --gtest_filter='RobotNoise.*'
run weak_motion build/tests/apps_tests --gtest_filter='WeakMotion.*'
run motion_strength build/tests/refine_tests --gtest_filter='MotionStrength.*'
if [ -d "$real" ]; then
  run import_visp_eye_in_hand build/bin/activecal_import --source=visp_eye_in_hand \
    --input="$real/visp_hand_eye/eye_in_hand" --out="$out/real/vispih"
  run import_visp_eye_to_hand build/bin/activecal_import --source=visp_eye_to_hand \
    --input="$real/visp_hand_eye/eye_to_hand" --out="$out/real/visp2h"
  run import_charuco build/bin/activecal_import --source=industrial_calibration \
    --input="$real/rosindustrial_charuco_eye_to_hand/cal_data.yaml" --out="$out/real/charuco"
  run import_tabb build/bin/activecal_import --source=tabb --input="$real/tabb_rwhec_dataset1" --out="$out/real/tabb"
  for set in vispih visp2h charuco tabb; do
    run "calibrate_$set" build/bin/activecal_calibrate --dataset="$out/real/$set" --out="$out/real/$set.yaml"
  done
  # docs/minima.md and docs/uncertainty.md: ours against the published answers
  run compare_published /usr/bin/python3 scripts/compare_published.py "$out/real"
else
  echo "== real sets: $real not found, skipped"
fi

# docs/minima.md
run random_scenes build/bin/activecal_experiment --flagfile=datasets/experiments/random_scenes.flags \
  --trials="$(trials 1000)" --out="$out/random_scenes"

echo "reproduce-results: $step steps, $failed failed; outputs in $out"
[ "$failed" -eq 0 ]
