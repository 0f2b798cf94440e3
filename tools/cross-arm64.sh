#!/usr/bin/env bash
# Cross-builds locomanip for arm64 (the Go2's Jetson) with Debian's cross toolchain and runs the unit tests under
# qemu-user. See tools/README.md, "arm64: cross build and tests under qemu".
#   tools/cross-arm64.sh              install what is missing, configure build-arm64/, build the unit tests, run them
#   tools/cross-arm64.sh --deps       install only
#   tools/cross-arm64.sh --no-deps    skip the install step (the packages are known to be there)
# Needs root (or sudo) for the install step only. Everything comes from Debian's archive.
#
# The :arm64 libraries come through multiarch, with these exceptions:
#   - Ipopt: coinor-libipopt1v5 is not Multi-Arch: same (it installs into /usr/lib, not /usr/lib/<triplet>), so
#     its arm64 package would remove the amd64 one, and coinor-libipopt-dev:arm64 drags in the arm64 MPI stack
#     (openmpi-bin:arm64 replaces openmpi-bin). yaml-cpp: libyaml-cpp-dev is not Multi-Arch: same either (its
#     runtime libyaml-cpp0.7 is). Their .debs are downloaded and unpacked into a private prefix
#     ($LOCOMANIP_ARM64_PREFIX) instead, Ipopt with a pkg-config file of our own; MUMPS, BLAS, LAPACK and the
#     yaml-cpp runtime (Multi-Arch: same) come through multiarch.
#   - Generators run on the build machine: idlc is the amd64 one of cyclonedds-tools (Cyclone's idlc_generate
#     looks for it outside the find root when cross-compiling), while the arm64 libddsc is linked.
# Every install is simulated first and refused if apt would remove a package: this script never takes a package
# away from the host build.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-all}"
case "$mode" in all | --deps | --no-deps) ;; *) echo "usage: tools/cross-arm64.sh [--deps | --no-deps]" >&2; exit 2 ;; esac
prefix="${LOCOMANIP_ARM64_PREFIX:-$HOME/.cache/locomanip-arm64/prefix}"
build_dir="${LOCOMANIP_ARM64_BUILD:-build-arm64}"
jobs="${LOCOMANIP_ARM64_JOBS:-2}"

SUDO=""
[[ $(id -u) -ne 0 ]] && SUDO=sudo
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

# apt-get install of the packages not installed yet, refused if apt would remove anything.
apt_install() {
  local missing=() p
  for p in "$@"; do installed "${p%%=*}" || missing+=("$p"); done
  ((${#missing[@]})) || return 0
  echo "cross-arm64: installing ${missing[*]}"
  [[ -n "${apt_updated:-}" ]] || { $SUDO apt-get update -qq; apt_updated=1; }
  local plan
  plan=$(apt-get install -s --no-install-recommends "${missing[@]}" 2>&1) || { echo "$plan" | tail -20 >&2; return 1; }
  if grep -q '^Remv' <<<"$plan"; then
    echo "cross-arm64: refusing: installing ${missing[*]} would remove:" >&2
    grep '^Remv' <<<"$plan" >&2
    return 1
  fi
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

install_deps() {
  if ! dpkg --print-foreign-architectures | grep -qx arm64; then
    $SUDO dpkg --add-architecture arm64
    $SUDO apt-get update -qq  # before the libc6:arm64 look-up below
    apt_updated=1
  fi
  # Build machine: the cross compilers, qemu, the generators and the architecture-independent headers
  # (Eigen, CLI11, nlohmann-json are Architecture: all and serve both builds).
  apt_install crossbuild-essential-arm64 qemu-user-static cmake pkg-config ccache \
    cyclonedds-tools libeigen3-dev libcli11-dev nlohmann-json3-dev
  # libc6:arm64 is the tests' libc under qemu (the toolchain file says why not the cross sysroot's). It is
  # Multi-Arch: same: the arm64 copy must have the host's version, and apt would otherwise upgrade the host's libc
  # under every running process to match a newer arm64 candidate. Ask for the host's version when the archive
  # still has it for arm64.
  local libc=() v
  v=$(dpkg-query -W -f='${Version}' libc6:amd64 2>/dev/null || true)
  if [[ -n "$v" ]] && apt-cache madison libc6:arm64 | grep -qF " $v "; then
    libc=("libc6:arm64=$v" "libc6-dev:arm64=$v")
  fi
  # Other Multi-Arch: same packages (openssl, zlib, krb5, linux-libc-dev...) may still be upgraded on the host to
  # the version the archive has for arm64: apt prints them.
  apt_install "${libc[@]}" \
    libsystemd-dev:arm64 libzstd-dev:arm64 cyclonedds-dev:arm64 \
    libmujoco-dev:arm64 libqhull-dev:arm64 libgtest-dev:arm64 libgmock-dev:arm64 libbenchmark-dev:arm64 \
    libmumps-seq-5.5:arm64 libblas3:arm64 liblapack3:arm64 libyaml-cpp0.7:arm64
  # MuJoCo's CMake config asks for OpenGL (find_dependency), tools/sim for the EGL, OSMesa and GLFW headers.
  apt_install libgl-dev:arm64 libglx-dev:arm64 libopengl-dev:arm64 libegl-dev:arm64 libosmesa6-dev:arm64 \
    libglfw3-dev:arm64 zlib1g-dev:arm64
  # iceoryx is only the optional reference of locomanip-bench-ipc (found QUIETly by tools/bench): skipped when it
  # cannot be co-installed.
  apt_install libiceoryx-posh-dev:arm64 libiceoryx-hoofs-dev:arm64 ||
    echo "cross-arm64: iceoryx :arm64 not installed; locomanip-bench-ipc builds without its reference"
  unpack_into_prefix
}

# The packages multiarch cannot co-install (see the header), unpacked into $prefix, never installed: $prefix/usr
# is a second arm64 root that the toolchain file searches. Their runtime dependencies come through multiarch.
unpacked=(coinor-libipopt1v5 coinor-libipopt-dev libyaml-cpp0.7 libyaml-cpp-dev)
unpack_into_prefix() {
  local stamp="$prefix/.unpacked" want p
  want=$(for p in "${unpacked[@]}"; do apt-cache policy "$p:arm64" | awk -v p="$p" '/Candidate/ {print p "=" $2}'; done)
  [[ -f "$stamp" && "$(cat "$stamp")" == "$want" ]] && return 0
  local dl deb
  dl=$(mktemp -d)
  (cd "$dl" && apt-get download -qq "${unpacked[@]/%/:arm64}")
  rm -rf "$prefix"
  mkdir -p "$prefix"
  for deb in "$dl"/*.deb; do dpkg-deb -x "$deb" "$prefix"; done
  rm -rf "$dl"
  # Ipopt's own ipopt.pc names /usr/lib, where the amd64 libipopt lives, and gcc's x86 directories; the shared
  # library carries its own NEEDED entries for MUMPS, BLAS and LAPACK.
  cat >"$prefix/usr/lib/pkgconfig/ipopt.pc" <<EOF
prefix=$prefix/usr
libdir=\${prefix}/lib
includedir=\${prefix}/include/coin

Name: IPOPT
Description: Interior Point Optimizer (arm64, unpacked by tools/cross-arm64.sh)
Version: 3.11.9
Libs: -L\${libdir} -lipopt
Cflags: -I\${includedir} -DHAVE_CSTDDEF
EOF
  echo "$want" >"$stamp"
  echo "cross-arm64: unpacked ${unpacked[*]} (arm64) into $prefix"
}

[[ "$mode" == --no-deps ]] || install_deps
[[ "$mode" == --deps ]] && exit 0

# The unit tests run under qemu: every in-process test executable of the numerics (model, mpc, wbc), ipc, config
# (daemon_unit_test: the deployment config and the safety state machine), the drivers' codecs and wire layouts,
# the runtime's clocks, the recorder's codec and the allocation guard. Excluded, and why (tools/README.md):
excluded_why=(
  "mpc_closed_loop_test: label slow, 20 min natively; under qemu (5-20x slower) hours"
  "ipc_stress_test: label stress, cross-process stress for minutes by design"
  "*_process_test, *_two_process_test, *_stack_test, daemon_supervisor/run/black_box_test, tools_check*_test,"
  "  record/replay/plot/terrain/robustness smoke tests: they start the stack's processes (each under its own qemu)"
  "  and wait for them on the wall clock"
  "go2_wire_dds_test, go2_foreign_writer_test: Cyclone DDS participants and discovery on the wall clock"
  "daemon_preflight_test: reads the build machine's /proc and /sys and forks with lowered limits (rlimits under"
  "  qemu-user are the emulator's)"
  "sim_*, teleop_*, tools_common_world_test, replay_unit_test, robustness_unit_test: they need the simulator"
  "  library (MuJoCo + EGL rendering) or the tools' stack; not numerics, and the build time on 2 cores"
  "Segment.SecondLiveWriterProcessIsRefusedWithItsPid, Segment.AReusedPidDoesNotMakeADeadWriterLookAlive,"
  "LockstepClock.EveryParticipantRunsExactlyAtItsDueTimes, LockstepClock.HigherRankSeesWhatLowerRankWroteAtTheSameInstant,"
  "LockstepClock.StalledParticipantIsEvictedAndTimeGoesOn: qemu answers /proc/self/stat itself and gives a"
  "  fork()ed child its parent's start time, while the kernel's /proc/<child>/stat has the child's own: a"
  "  channel writer's or clock participant's (pid, start time) identity (ipc::ProcessRunning) never matches"
  "  under qemu, so a forked writer or participant looks dead"
)
# Test cases of the built executables excluded (the five above).
excluded_cases=(
  Segment.SecondLiveWriterProcessIsRefusedWithItsPid Segment.AReusedPidDoesNotMakeADeadWriterLookAlive
  LockstepClock.EveryParticipantRunsExactlyAtItsDueTimes LockstepClock.HigherRankSeesWhatLowerRankWroteAtTheSameInstant
  LockstepClock.StalledParticipantIsEvictedAndTimeGoesOn
)
unit_tests=(
  model_description_test model_algorithms_test model_mujoco_consistency_test
  mpc_stage_derivatives_test mpc_problem_test mpc_front_end_test mpc_velocity_integral_test mpc_open_loop_test
  mpc_riccati_recursion_test mpc_riccati_solver_test mpc_kinocentroidal_model_test mpc_kinocentroidal_problem_test
  mpc_compute_latency_test mpc_warm_start_chain_test mpc_deadline_predictor_test
  wbc_qp_dense_qp_test wbc_whole_body_test wbc_estimator_test
  ipc_channel_test drivers_supervisor_gate_test go2_wire_unit_test go2_no_alloc_test
  kinova_codec_test kinova_transport_test kinova_protocol_sim_test
  daemon_unit_test daemon_clock_test daemon_arrival_loop_test record_unit_test alloc_guard_test
)

export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/locomanip-ccache-arm64}"
cmake -S . -B "$build_dir" -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
  -DLOCOMANIP_ARM64_PREFIX="$prefix" -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$build_dir" -j"$jobs" --target "${unit_tests[@]}"

# Suite.Case names of the built executables, listed under qemu as ctest would run them.
qemu=(qemu-aarch64-static)  # no -L: see cmake/toolchains/aarch64-linux-gnu.cmake
ids=()
while IFS= read -r name; do
  [[ " ${excluded_cases[*]} " == *" $name "* ]] || ids+=("$name")
done < <(
  for t in "${unit_tests[@]}"; do "${qemu[@]}" "$build_dir/tests/$t" --gtest_list_tests | awk '
    /^[^ ]/ {suite=$1} /^  / {print suite $1}'; done)
echo "cross-arm64: ${#ids[@]} tests from ${#unit_tests[@]} executables (${#excluded_cases[@]} cases excluded)," \
  "under $("${qemu[@]}" --version | head -1)"
log="$build_dir/cross-arm64-ctest.log"
rc=0
ctest --test-dir "$build_dir" --output-on-failure -j"$jobs" --timeout 1800 \
  -R "^($(printf '%s|' "${ids[@]}" | sed 's/|$//; s/\./\\./g'))\$" 2>&1 | tee "$log" || rc=$?
passed=$(grep -cE '^ *[0-9]+/[0-9]+ Test +#[0-9]+: .* +Passed' "$log" || true)
skipped=$(grep -cE '^ *[0-9]+/[0-9]+ Test +#[0-9]+: .*\*\*\*Skipped' "$log" || true)
failed=$(grep -cE '^ *[0-9]+/[0-9]+ Test +#[0-9]+: .*(\*\*\*Failed|\*\*\*Timeout|\*\*\*Exception|\*\*\*Not Run|Subprocess aborted|Child aborted|SEGFAULT)' "$log" || true)
echo
echo "cross-arm64: excluded under qemu:"
printf '  %s\n' "${excluded_why[@]}"
echo "cross-arm64: ${#excluded_cases[@]} test cases of the built executables excluded"
echo "cross-arm64 (arm64 under qemu): $passed passed, $failed failed, $skipped skipped"
exit "$rc"
