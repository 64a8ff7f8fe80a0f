#!/usr/bin/env bash
# Installs the dependencies, builds activecal (Release, -j2), runs every
# test through ctest and checks the install (scripts/install-check.sh). With ACTIVECAL_SANITIZE=1 it then builds a second tree
# with ASan + UBSan and runs the whole suite again under them.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/install-deps.sh
jobs="${ACTIVECAL_JOBS:-2}"

launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

exclude=""  # ctest -E pattern of tests left out of a suite
run_suite() {  # build_dir, extra cmake args...
  local dir="$1"; shift
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "$@" >/dev/null
  cmake --build "$dir" -j"$jobs"
  if [ -n "$exclude" ]; then
    (cd "$dir" && ctest --output-on-failure -j"$jobs" --timeout 900 -E "$exclude")
  else
    (cd "$dir" && ctest --output-on-failure -j"$jobs" --timeout 900)
  fi
}

run_suite build
# The install, the examples built against it, Python from it, the .deb.
scripts/install-check.sh build
if [ "${ACTIVECAL_SANITIZE:-0}" = "1" ]; then
  # -O1: instrumented -O3 builds take about twice as long to compile on 2 cores.
  # ceres::GradientChecker's ProbeResults is allocated inside Debian's
  # uninstrumented libceres and destroyed in our instrumented code, which ASan
  # reports as a heap-buffer-overflow; the same tests are clean under valgrind
  # in the plain build, so the gradient checks are left out of this suite only.
  # The real image sets' tests (minutes of solving under ASan, and the same
  # code paths as the synthetic tests) run in the plain suite only, as do the
  # slowest end-to-end groups, so that CI stays well inside 90 minutes
  # on 2 cores: the hostile-input tables (288 and 49 program runs), the
  # recordings' and users' files' end-to-end runs (their readers run under the
  # sanitizers in the fuzz step, and FuzzCorpus replays every valid and
  # damaged seed bag, ROS 1, .db3 and MCAP, in this suite), the report page
  # in chromium and the convention check's real-set cases.
  exclude="Gradient|RealData|Reliability\.HostileInput|Rosbag|Ros2Bag|UsersFiles|ReportPage|ConventionCheckNames"
  echo "== the suite again under AddressSanitizer and UndefinedBehaviorSanitizer (without the gradient checks and real-data runs)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS="suppressions=$root/tests/sanitizer/lsan.supp:print_suppressions=0" \
    run_suite build-sanitize -DACTIVECAL_SANITIZE=ON -DACTIVECAL_BUILD_BENCHMARKS=OFF \
      -DCMAKE_BUILD_TYPE=None "-DCMAKE_CXX_FLAGS=-O1 -DNDEBUG"
fi
