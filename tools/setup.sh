#!/usr/bin/env bash
# ppi set-up on Debian 12, as root (or with sudo available).
#   tools/setup.sh run    install missing packages, build the ppi executable, run the default example
#   tools/setup.sh test   install missing packages, build, run the whole test suite
#   tools/setup.sh asan   the test suite again under AddressSanitizer + UBSan (build-asan/)
#   tools/setup.sh fuzz   build the spec-parser fuzzer with clang and run it for 60 s
# Idempotent: when every package is present and the build is current it only re-runs the job.
set -euo pipefail
mode=${1:-run}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

packages=(g++ cmake ninja-build ccache pkg-config libeigen3-dev libboost-dev libboost-random-dev
          catch2 libfmt-dev libcli11-dev nlohmann-json3-dev coinor-libclp-dev gnuplot-nox libpng-dev libbox2d-dev libompl-dev libdlib-dev)
[ "$mode" = fuzz ] && packages+=(clang libclang-rt-14-dev)
# Open MPI is optional for ppi (mpirun -n K ppi infer|sweep); the test suite runs 2- and 3-rank jobs.
[ "$mode" = test ] && packages+=(libopenmpi-dev openmpi-bin)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "ppi setup: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

jobs=$(nproc 2>/dev/null || echo 2)
configure_and_build() {  # dir [extra cmake args...] [-- targets...]   (no targets: build everything)
  local dir=$1 args=() targets=(); shift
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do args+=("$1"); shift; done
  [ $# -gt 0 ] && shift && targets=(--target "$@")
  cmake -S "$root" -B "$root/$dir" -G Ninja -DPPI_WERROR=ON "${args[@]}" >/dev/null
  cmake --build "$root/$dir" -j"$jobs" "${targets[@]}"
}

case "$mode" in
  run)
    # Only the ppi executable, not the tests and benchmarks. The configuration is the same as
    # `test`'s, so alternating run and test in build/ never reconfigures or rebuilds what is current.
    configure_and_build build -DCMAKE_BUILD_TYPE=Release -- ppi
    "$root/build/ppi" infer "$root/examples/tiger_short.ppl" --threads "$jobs"  # MAIN JOB (the run job's command: this one line)
    ;;
  test)
    configure_and_build build -DCMAKE_BUILD_TYPE=Release
    ctest --test-dir "$root/build" --output-on-failure -j"$jobs"
    ;;
  asan)
    # -O1 -g1: sanitizer reports keep file:line while the build stays cheap on 2 cores.
    # Warnings are already errors in the Release build above; with sanitizers GCC 12 also emits
    # false -Wmaybe-uninitialized reports from libstdc++ headers (<regex> via Catch2), so this
    # build does not turn warnings into errors.
    configure_and_build build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
      -DPPI_SANITIZE=ON -DPPI_BUILD_BENCH=OFF -DPPI_WERROR=OFF
    # The doc blocks are left out here: they run real experiments (the tutorial's and the command
    # line page's sweeps are most of the time under the sanitizers) with commands the CLI tests
    # already run under them. So is the 20-SIGKILL resume of ppi infer (six minutes under the
    # sanitizers): the same checkpoints are written and read here by the sweep's SIGKILL test and
    # the other resume tests.
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --test-dir "$root/build-asan" --output-on-failure -j"$jobs" -L quick -LE docs \
        -E '^ppi infer --resume after 20 SIGKILLs'
    ;;
  fuzz)
    bash "$root/fuzz/run.sh" "${PPI_FUZZ_SECONDS:-60}"
    ;;
  *)
    echo "usage: tools/setup.sh run|test|asan|fuzz" >&2
    exit 2
    ;;
esac
