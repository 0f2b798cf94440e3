#!/usr/bin/env bash
# libFuzzer targets of tests/fuzz (issue #20, point 4; tests/fuzz/README.md): a clang build in build-fuzz/ with
# every locomanip target instrumented (-fsanitize=fuzzer-no-link,address,undefined) and the fuzz targets linked
# with -fsanitize=fuzzer.
#   tools/fuzz.sh build                     configure and build build-fuzz/ (the fuzz targets only)
#   tools/fuzz.sh smoke [SECONDS] [TARGET...]  each target over its corpus (every seed and regression input),
#                                           then fuzzing for SECONDS (default 10); non-zero on any crash, leak,
#                                           timeout, out-of-memory or sanitizer report
#   tools/fuzz.sh long [SECONDS] [TARGET...]   each target for SECONDS (default 600), one after the other, in
#                                           libFuzzer's fork mode so that a finding does not end the run;
#                                           prints executions and findings per target (non-zero if any)
#   tools/fuzz.sh seeds                     regenerates the binary seeds of tests/fuzz/corpus (fuzz_seed_gen)
#   tools/fuzz.sh list                      the targets
# Environment: FUZZ_JOBS (build parallelism, default 2, at most 2), FUZZ_DIR (default build-fuzz),
# CLANG_VERSION (default 14), FUZZ_ARGS (extra libFuzzer flags, e.g. -only_ascii=1),
# LOCOMANIP_FUZZ_STRICT_ERRORS=0 (the YAML targets accept any std::exception, not only config::ConfigError),
# FUZZ_EXCLUDE_REGRESSIONS=1 (leave out the regress-* inputs of known, unfixed bugs, to fuzz past them).
# New inputs found while fuzzing go to $FUZZ_DIR/fuzz-work/<target>/ (never into the repository); crash inputs to
# $FUZZ_DIR/fuzz-artifacts/<target>/, to be copied to tests/fuzz/corpus/<target>/ as regression inputs.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"
dir="${FUZZ_DIR:-build-fuzz}"
clang_version="${CLANG_VERSION:-14}"
jobs="${FUZZ_JOBS:-2}"
(( jobs > 2 )) && jobs=2
targets_all=(fuzz_go2_frame fuzz_kinova_codec fuzz_deployment_config fuzz_scenario fuzz_world_spec
             fuzz_mcap_reader fuzz_message_codec fuzz_campaign_json)

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
}

build() {
  export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/locomanip-ccache}" CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=true
  # "fuzz" in LOCOMANIP_COMPONENTS is what makes tests/CMakeLists.txt add tests/fuzz (no top-level folder has
  # that name); the other components are the usual ones, so the configure step is the normal one.
  CC="clang-$clang_version" CXX="clang++-$clang_version" cmake -S . -B "$dir" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMANIP_FUZZ=ON -DLOCOMANIP_NATIVE=OFF \
    -DLOCOMANIP_BUILD_TESTS=ON -DLOCOMANIP_BUILD_BENCH=ON \
    -DLOCOMANIP_COMPONENTS="ipc;record;config;daemon;model;drivers;mpc;wbc;tools;systemd;fuzz"
  cmake --build "$dir" -j"$jobs" --target "${targets_all[@]}" fuzz_seed_gen
}

# Options shared by every run: an input taking more than 10 s is a hang; libFuzzer's default memory bound
# (2048 MB RSS, the same for a single malloc) stays.
fuzz_env() {
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:allocator_may_return_null=0}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
}

# run_target <target> <seconds> <log> <mode>: fuzzes with the repository corpus as seeds (staged into
# $dir/fuzz-seeds/<target>, so nothing is ever written into tests/fuzz/corpus); returns libFuzzer's status, also
# non-zero when the log has a report. smoke: one process, stops at the first finding. long: -fork=1 with
# crashes, timeouts and out-of-memory ignored, so that a known bug does not end the run; every finding is still
# saved under the artifact prefix and counted.
run_target() {
  local t="$1" seconds="$2" log="$3" mode="$4"
  local bin="$dir/fuzz/$t" work="$dir/fuzz-work/$t" artifacts="$dir/fuzz-artifacts/$t/" seeds="$dir/fuzz-seeds/$t"
  [[ -x "$bin" ]] || { echo "$bin missing: run tools/fuzz.sh build" >&2; return 2; }
  mkdir -p "$work" "$artifacts"
  rm -rf "$seeds" && mkdir -p "$seeds"
  local f
  for f in tests/fuzz/corpus/"$t"/*; do
    [[ -f "$f" ]] || continue
    # regress-* are the inputs of bugs found here (tests/fuzz/README.md): they fail until the bug is fixed.
    [[ "${FUZZ_EXCLUDE_REGRESSIONS:-0}" == 1 && "$(basename "$f")" == regress-* ]] && continue
    cp "$f" "$seeds/"
  done
  local status=0 extra=()
  touch "$dir/fuzz-logs/.start-$t"
  if [[ "$mode" == long ]]; then
    extra=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 -timeout=5)
  else
    extra=(-timeout=10)
  fi
  # shellcheck disable=SC2086
  "$bin" -max_total_time="$seconds" "${extra[@]}" -print_final_stats=1 -artifact_prefix="$artifacts" \
    ${FUZZ_ARGS:-} "$work" "$seeds" >"$log" 2>&1 || status=$?
  if [[ "$mode" == long ]]; then
    # Fork mode's exit status and counters miss some findings (a job killed at the end): the artifacts decide.
    status=0
    [[ -n "$(new_artifacts "$t")" ]] && status=1
  elif grep -qE "ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|FUZZ PROPERTY VIOLATED|SUMMARY: " \
      "$log"; then
    (( status == 0 )) && status=1
  fi
  return "$status"
}

# The crash-/timeout-/oom-/leak- inputs saved by the last run of a target.
new_artifacts() {
  find "$dir/fuzz-artifacts/$1" -type f -newer "$dir/fuzz-logs/.start-$1" 2>/dev/null | sort
}

# The executions of a finished run: libFuzzer's "Done N runs in S second(s)", in fork mode its last "#N: ..." status
# line, else the final stats of a run that stopped early.
executions() {
  local log="$1" n
  n=$(sed -n 's/^Done \([0-9]*\) runs in \([0-9]*\) second.*/\1 runs in \2 s/p' "$log" | tail -1)
  [[ -n "$n" ]] || n=$(sed -n 's/^#\([0-9]*\): cov: .* time: \([0-9]*\)s.*/\1 runs in \2 s/p' "$log" | tail -1)
  [[ -n "$n" ]] || n="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1) runs (stopped early)"
  echo "$n"
}

# run_all <seconds> <mode> targets...: one target at a time, a summary line each.
run_all() {
  local seconds="$1" mode="$2"; shift 2
  local targets=("$@")
  (( ${#targets[@]} > 0 )) || targets=("${targets_all[@]}")
  fuzz_env
  mkdir -p "$dir/fuzz-logs"
  local failed=() t log status
  for t in "${targets[@]}"; do
    log="$dir/fuzz-logs/$t.$mode.log"
    status=0
    echo "== $t: $mode ${seconds} s (log $log)"
    run_target "$t" "$seconds" "$log" "$mode" || status=$?
    local cov corpus
    cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 || true)
    local findings
    findings=$(grep -oE 'oom/timeout/crash: [0-9]+/[0-9]+/[0-9]+' "$log" | tail -1 || true)
    corpus=$(grep -oE 'corp: [0-9]+(/[0-9]+[a-zA-Z]*)?' "$log" | tail -1 || true)
    if (( status == 0 )); then
      echo "   ok: $(executions "$log"), $cov, $corpus${findings:+, $findings}"
    else
      echo "   FAILED (status $status) after $(executions "$log")${findings:+, $findings}"
      local a
      for a in $(new_artifacts "$t"); do echo "     input: $a ($(stat -c %s "$a") bytes)"; done
      if [[ "$mode" == smoke ]]; then
        grep -E -A25 "ERROR: |runtime error:|FUZZ PROPERTY VIOLATED|Test unit written" "$log" | head -40 |
          sed 's/^/     /'
      else
        echo "     reproduce: $dir/fuzz/$t <input> (prints the report)"
      fi
      failed+=("$t")
    fi
  done
  if (( ${#failed[@]} > 0 )); then
    echo "FAILED: ${failed[*]} (inputs in $dir/fuzz-artifacts/<target>/)"
    return 1
  fi
  echo "all ${#targets[@]} targets clean"
}

seeds() {
  [[ -x "$dir/fuzz/fuzz_seed_gen" ]] || { echo "run tools/fuzz.sh build first" >&2; exit 2; }
  fuzz_env
  "$dir/fuzz/fuzz_seed_gen" tests/fuzz/corpus
}

cmd="${1:-}"
[[ -n "$cmd" ]] || usage
shift
case "$cmd" in
  build) build ;;
  smoke) secs="${1:-10}"; [[ $# -gt 0 ]] && shift; run_all "$secs" smoke "$@" ;;
  long) secs="${1:-600}"; [[ $# -gt 0 ]] && shift; run_all "$secs" long "$@" ;;
  seeds) seeds ;;
  list) printf '%s\n' "${targets_all[@]}" ;;
  *) usage ;;
esac
