#!/usr/bin/env bash
# The whole test suite, repeated under CPU load (issue #20 point 5: "passes 20 of 20 repeats while stress-ng
# --cpu 2 loads the machine"). Starts `stress-ng --cpu N` at normal priority for the whole run, then runs
# `ctest -j J` R times in BUILD, and prints one line per repeat (passed, failed, the failed tests' names, wall
# time) and a summary. Each repeat's ctest output (with the output of every failed test) is kept in
# OUT/repeat-K.log, and for a failed repeat ctest's full record (every test's command line and output,
# Testing/Temporary/LastTest.log) in OUT/repeat-K.LastTest.log: a failure seen once in twenty is worth every
# line it left. Exit 0 when every repeat passed.
#
#   tools/stress-repeats.sh [--repeats R (20)] [--cpus N (nproc)] [--jobs J (2)] [--build DIR (build)]
#                           [--out DIR (out/stress-repeats)] [--until HH:MM]   # stop starting repeats after then
set -euo pipefail
repeats=20 cpus=$(nproc) jobs=2 build=build out=out/stress-repeats until=""
while (($#)); do
  case "$1" in
    --repeats) repeats=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --until) until=$2; shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) echo "stress-repeats: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
command -v stress-ng >/dev/null || { echo "stress-repeats: stress-ng not found: apt-get install stress-ng" >&2; exit 2; }
[[ -f "$build/CTestTestfile.cmake" ]] || { echo "stress-repeats: $build is not a configured build" >&2; exit 2; }
mkdir -p "$out"
stress-ng --cpu "$cpus" --timeout 0 --quiet &
stress_pid=$!
trap 'kill "$stress_pid" 2>/dev/null; wait "$stress_pid" 2>/dev/null || true' EXIT
passed_repeats=0 ran=0
for ((k = 1; k <= repeats; ++k)); do
  if [[ -n "$until" && "$(date +%H:%M)" > "$until" ]]; then
    echo "stress-repeats: $until passed: no more repeats started"
    break
  fi
  start=$(date +%s)
  rc=0
  ctest --test-dir "$build" -j "$jobs" --output-on-failure > "$out/repeat-$k.log" 2>&1 || rc=$?
  ran=$k
  secs=$(( $(date +%s) - start ))
  summary=$(grep -E '^[0-9]+% tests passed' "$out/repeat-$k.log" || echo "no ctest summary")
  failed=$(sed -n '/The following tests FAILED:/,$p' "$out/repeat-$k.log" | grep -E '^\s+[0-9]+ - ' | \
           sed -E 's/^\s+[0-9]+ - //' | tr '\n' ';' || true)
  if ((rc == 0)); then
    passed_repeats=$((passed_repeats + 1))
  else
    cp "$build/Testing/Temporary/LastTest.log" "$out/repeat-$k.LastTest.log" 2>/dev/null || true
  fi
  echo "repeat $k/$repeats: $summary (${secs} s)${failed:+ failed: $failed}"
done
echo "stress-repeats: $passed_repeats of $ran repeats passed under stress-ng --cpu $cpus (ctest -j $jobs, $build)"
((passed_repeats == ran && ran > 0))
