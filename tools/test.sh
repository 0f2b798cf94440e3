#!/usr/bin/env bash
# README command (2): set up a fresh Debian 12 machine, build everything, run the whole test suite; then
#   - build the numerics tests (model, mpc, wbc and its QP solver) again portable (-DLOCOMANIP_NATIVE=OFF,
#     -march=x86-64-v2) and run them there too, since -march=native makes the floating-point path follow the
#     build CPU (AVX2 and AVX-512 round differently) and a result must not depend on it;
#   - build the ipc, daemon and driver tests with AddressSanitizer + UndefinedBehaviorSanitizer and again with
#     ThreadSanitizer and run them; a report from any process (the test or a child it started) fails the stage;
#   - build the libFuzzer targets (clang-14, tests/fuzz) and run each over its corpus, regression inputs
#     included, plus a few seconds of fuzzing (tools/fuzz.sh smoke); any finding fails the stage.
#   tools/test.sh                      every stage: native, portable, both sanitizers, fuzz smoke
#   tools/test.sh --native             the native build and the whole suite only
#   tools/test.sh --portable           the portable numerics stage only
#   tools/test.sh --fuzz [SECONDS]     the fuzz smoke only (default 5 s of fuzzing per target)
#   tools/test.sh --sanitize address   ASan + UBSan stage only (build-asan/)
#   tools/test.sh --sanitize thread    TSan stage only (build-tsan/)
set -euo pipefail
cd "$(dirname "$0")/.."
stage="${1:-all}"
sanitizer="${2:-}"
usage() { echo "usage: tools/test.sh [--native | --portable | --fuzz [SECONDS] | --sanitize address|thread]" >&2; exit 2; }
case "$stage" in
  all|--native|--portable) [[ -z "$sanitizer" ]] || usage ;;
  --fuzz) [[ -z "$sanitizer" || "$sanitizer" =~ ^[0-9]+$ ]] || usage ;;
  --sanitize) [[ "$sanitizer" == address || "$sanitizer" == thread ]] || usage ;;
  *) usage ;;
esac
bash tools/install-deps.sh

# Runs the tests of the given executables (built in $1) through ctest: ctest names the tests Suite.Case and
# lists those of unbuilt executables too, so the built ones are selected by name.
run_built_tests() {
  local dir="$1"; shift
  local ids=() name
  while IFS= read -r name; do ids+=("$name"); done < <(
    for t in "$@"; do "$dir"/tests/"$t" --gtest_list_tests | awk '
      /^[^ ]/ {suite=$1} /^  / {print suite $1}'; done)
  echo "$dir: ${#ids[@]} tests from $# executables"
  ctest --test-dir "$dir" --output-on-failure -j"$(nproc)" --timeout 900 \
        -R "^($(printf '%s|' "${ids[@]}" | sed 's/|$//; s/\./\\./g'))\$"
}

if [[ "$stage" == all || "$stage" == --native ]]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo
  cmake --build build -j"$(nproc)"
  ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900
fi

if [[ "$stage" == all || "$stage" == --portable ]]; then
  # The numerics tests that need no stack of processes (those run natively above).
  numerics=(model_description_test model_algorithms_test model_mujoco_consistency_test
            mpc_stage_derivatives_test mpc_problem_test mpc_front_end_test mpc_velocity_integral_test
            mpc_open_loop_test mpc_riccati_recursion_test mpc_riccati_solver_test mpc_compute_latency_test
            mpc_kinocentroidal_model_test mpc_kinocentroidal_problem_test mpc_deadline_predictor_test
            wbc_qp_dense_qp_test wbc_whole_body_test wbc_estimator_test)
  cmake -S . -B build-portable -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMANIP_NATIVE=OFF
  cmake --build build-portable -j"$(nproc)" --target "${numerics[@]}"
  echo "portable: -march=$(grep -m1 LOCOMANIP_PORTABLE_ARCH:STRING build-portable/CMakeCache.txt | cut -d= -f2)"
  run_built_tests build-portable "${numerics[@]}"
fi

sanitize_stage() {
  local kind="$1" dir
  dir="build-$([[ "$kind" == address ]] && echo asan || echo tsan)"
  # The shared-memory channels, the lockstep clock, the supervisor and the drivers: the lock-free and
  # multi-process code (tests/ipc, tests/daemon, tests/drivers).
  local targets=(ipc_channel_test ipc_stress_test
                 daemon_unit_test daemon_clock_test daemon_arrival_loop_test daemon_supervisor_test
                 daemon_black_box_test daemon_run_test
                 kinova_codec_test kinova_transport_test kinova_protocol_sim_test kinova_two_process_test
                 go2_wire_unit_test go2_wire_dds_test go2_two_process_test go2_no_alloc_test go2_driver_process_test
                 alloc_guard_test)
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMANIP_SANITIZE="$kind" -DLOCOMANIP_BUILD_BENCH=OFF
  cmake --build "$dir" -j"$(nproc)" --target "${targets[@]}"
  # Every process writes its reports to a file here (child processes included), so none is lost in a
  # test's captured output; suppressions say why each exists (tools/sanitizers/).
  local reports="$dir/sanitizer-reports"
  rm -rf "$reports" && mkdir -p "$reports"
  local supp="$(pwd)/tools/sanitizers"
  export ASAN_OPTIONS="log_path=$(pwd)/$reports/asan:detect_leaks=1:abort_on_error=0:halt_on_error=1"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="log_path=$(pwd)/$reports/ubsan:print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
  export TSAN_OPTIONS="log_path=$(pwd)/$reports/tsan:halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"
  local status=0
  run_built_tests "$dir" "${targets[@]}" || status=$?
  local count
  count=$(find "$reports" -type f | wc -l)
  echo "sanitize $kind: $count report file(s) in $reports"
  if (( count > 0 )); then
    for f in "$reports"/*; do echo "--- $f"; head -60 "$f"; done
    status=1
  fi
  unset ASAN_OPTIONS LSAN_OPTIONS UBSAN_OPTIONS TSAN_OPTIONS
  return "$status"
}
if [[ "$stage" == --sanitize ]]; then
  sanitize_stage "$sanitizer"
elif [[ "$stage" == all ]]; then
  sanitize_stage address
  sanitize_stage thread
fi

if [[ "$stage" == all || "$stage" == --fuzz ]]; then
  # Seconds of fuzzing per target after its corpus: a smoke, not a campaign (tests/fuzz/README.md for those).
  bash tools/fuzz.sh build
  bash tools/fuzz.sh smoke "${sanitizer:-5}"
fi
