#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/fuzz.cmake) with clang and runs each for SECONDS.
#
#   tools/fuzz.sh [SECONDS] [TARGET...]          every target (or those named), 5 s each
#   tools/fuzz.sh --merge [SECONDS] [TARGET...]  the same, then merges what grew the coverage
#                                                into tests/fuzz/corpus/<target>/
#   tools/fuzz.sh --runs N [SECONDS] [TARGET...] each stops at N executions or SECONDS, first
#   tools/fuzz.sh --list                         the target names
#
# Builds in build-fuzz/ (VTOL_FUZZ_BUILD=DIR for another): CXX=clang++ CC=clang, -DVTOL_FUZZ=ON,
# tests and benchmarks off, -O2 with asserts kept, only the fuzz targets. Each target runs under
# ASan + UBSan (leak detection on) on a copy of its seed corpus tests/fuzz/corpus/<target>/ (the
# repository's corpus grows only with --merge), with tests/fuzz/<target>.dict when there is one,
# in build-fuzz/fuzz-run/<target>/ (log, corpus, any crash-*/leak-*/timeout-* input). Prints one
# row per target: executions, executions per second, corpus files and bytes at the end, coverage
# (libFuzzer's cov: edges and ft: features), and the result: ok, or what was found (crash, leak,
# UBSan, property, timeout, oom) from the exit status and the log. Exits 1 on any finding.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VTOL_FUZZ_BUILD:-$root/build-fuzz}"
merge=0
list=0
runs=-1
while [[ $# -gt 0 && "$1" == --* ]]; do
  case "$1" in
    --merge) merge=1 ;;
    --list) list=1 ;;
    --runs)
      runs="${2:-}"
      [[ "$runs" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: --runs needs a number" >&2; exit 2; }
      shift
      ;;
    *)
      awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"
      exit 2
      ;;
  esac
  shift
done
seconds=5
if [[ $# -gt 0 && "$1" =~ ^[0-9]+$ ]]; then
  seconds="$1"
  shift
fi

command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ not found (tools/install-deps.sh)" >&2; exit 1; }

configure_log="$build/fuzz-configure.log"
mkdir -p "$build"
if ! CXX=clang++ CC=clang cmake -S "$root" -B "$build" -DVTOL_FUZZ=ON -DVTOL_BUILD_BENCH=OFF \
  -DVTOL_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_CXX_FLAGS_FUZZ="-O2 -gline-tables-only" \
  -DCMAKE_C_FLAGS_FUZZ="-O2 -gline-tables-only" >"$configure_log" 2>&1; then
  cat "$configure_log" >&2
  exit 1
fi
mapfile -t all_targets < "$build/fuzz_targets.txt"
if [[ $list -eq 1 ]]; then
  printf '%s\n' "${all_targets[@]}"
  exit 0
fi
targets=("$@")
[[ ${#targets[@]} -eq 0 ]] && targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  printf '%s\n' "${all_targets[@]}" | grep -qx "$t" || { echo "fuzz.sh: no target $t" >&2; exit 2; }
done

build_log="$build/fuzz-build.log"
if ! cmake --build "$build" --target "${targets[@]}" -j "$(nproc)" >"$build_log" 2>&1; then
  tail -n 40 "$build_log" >&2
  exit 1
fi

# What a run found, from its exit status and log.
finding() {
  local status="$1" log="$2"
  if [[ $status -eq 0 ]]; then echo ok; return; fi
  if grep -q 'fuzz property failed\|mavlink parser property failed' "$log"; then echo property
  elif grep -q 'ERROR: LeakSanitizer' "$log"; then echo leak
  elif grep -q 'runtime error:' "$log"; then echo UBSan
  elif grep -q 'ERROR: AddressSanitizer' "$log"; then echo ASan
  elif grep -q 'ALARM: working on the last Unit' "$log"; then echo timeout
  elif grep -q 'out-of-memory' "$log"; then echo oom
  else echo "crash($status)"; fi
}

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
found=0
printf '%-22s %12s %9s %14s %6s %7s  %s\n' target execs exec/s corpus cov ft result
for t in "${targets[@]}"; do
  run="$build/fuzz-run/$t"
  rm -rf "$run"
  mkdir -p "$run/corpus"
  seeds="$root/tests/fuzz/corpus/$t"
  [[ -d "$seeds" ]] && cp -r "$seeds/." "$run/corpus/"
  args=(-max_total_time="$seconds" -runs="$runs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$run/")
  [[ -f "$root/tests/fuzz/$t.dict" ]] && args+=(-dict="$root/tests/fuzz/$t.dict")
  status=0
  "$build/$t" "${args[@]}" "$run/corpus" >"$run/log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$run/log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$run/log" | tail -n 1)
  last=$(grep -E '^#[0-9]+' "$run/log" | grep 'cov: ' | tail -n 1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  files=$(find "$run/corpus" -type f | wc -l)
  bytes=$(du -sb "$run/corpus" | cut -f1)
  result=$(finding "$status" "$run/log")
  if [[ "$result" != ok ]]; then
    found=1
    artifact=$(ls "$run"/crash-* "$run"/leak-* "$run"/timeout-* "$run"/oom-* 2>/dev/null |
      head -n 1 || true)
    result="$result ${artifact:-} (log $run/log)"
  fi
  printf '%-22s %12s %9s %14s %6s %7s  %s\n' "$t" "${execs:-?}" "${rate:-?}" \
    "$files/${bytes}b" "${cov:-?}" "${ft:-?}" "$result"
  if [[ $merge -eq 1 && $status -eq 0 ]]; then
    mkdir -p "$seeds"
    "$build/$t" -merge=1 "$seeds" "$run/corpus" >"$run/merge.log" 2>&1
  fi
done
exit "$found"
