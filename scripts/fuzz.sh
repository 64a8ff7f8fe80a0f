#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a
# bounded time on a copy of its seed corpus. Crashes found are written to
# build-fuzz/crashes/ and fail the run; keep each as a regression case in
# tests/fuzz/corpus/. Skips (exit 0) when clang or its fuzzer runtime is absent.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seconds="${ACTIVECAL_FUZZ_SECONDS:-60}"
if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz: clang++ not found, fuzzing skipped"; exit 0
fi
if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
     clang++ -x c++ -fsanitize=fuzzer - -o /tmp/activecal-fuzz-probe 2>/dev/null; then
  echo "fuzz: clang's libFuzzer runtime (libclang-rt-14-dev) not found, fuzzing skipped"; exit 0
fi
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# -O1 with line tables only: the sanitizers' reports keep file and line, and
# the tree builds in less time than RelWithDebInfo's -O2 -g (CI's budget);
# NDEBUG as there.
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=None "-DCMAKE_CXX_FLAGS=-O1 -gline-tables-only -DNDEBUG" \
  "${launcher[@]}" \
  -DACTIVECAL_FUZZ=ON -DACTIVECAL_SANITIZE=ON -DACTIVECAL_BUILD_TESTS=OFF \
  -DACTIVECAL_BUILD_BENCHMARKS=OFF >/dev/null
targets=$(for f in tests/fuzz/*_fuzzer.cc; do basename "$f" .cc; done)
# shellcheck disable=SC2086
cmake --build build-fuzz -j"${ACTIVECAL_JOBS:-2}" --target $targets
mkdir -p build-fuzz/crashes
# The targets are single-threaded: run as many at once as there are jobs, so
# each still gets its full time while the step takes 1/jobs of the wall clock.
fuzz_one() {  # fuzzer binary; exit status 1 when it found a crash
  local fuzzer="$1" name corpus
  name="$(basename "$fuzzer" _fuzzer)"
  corpus="build-fuzz/corpus/$name"
  mkdir -p "$corpus"
  cp -r "tests/fuzz/corpus/$name/." "$corpus/" 2>/dev/null || true
  if ! "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
        -artifact_prefix=build-fuzz/crashes/"$name"- "$corpus" 2>build-fuzz/"$name".log; then
    echo "fuzz: $name found a crash (see build-fuzz/$name.log and build-fuzz/crashes/)"; return 1
  fi
  echo "== fuzzed $name for ${seconds}s: $(grep -E "^#[0-9]+.*DONE|^Done [0-9]+ runs" build-fuzz/"$name".log | tail -1 || true)"
}
status=0
pids=()
for fuzzer in build-fuzz/fuzz/*_fuzzer; do
  while [ "$(jobs -rp | wc -l)" -ge "${ACTIVECAL_JOBS:-2}" ]; do wait -n || status=1; done
  fuzz_one "$fuzzer" &
  pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit $status
