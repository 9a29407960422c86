#!/usr/bin/env bash
# Builds the fuzzers with clang in build-fuzz/ and runs each for a bounded time on a seed corpus:
# the .ppl parser (seeds: examples/, tests/lang/golden/) for SECONDS, then the .POMDP reader
# (seeds: built-in problems as ppi exports them), the history reader
# (seeds: histories ppi simulates) and the FSC JSON reader (seeds: controllers ppi solves) for
# SECONDS/2 each. Exits non-zero if libFuzzer finds a crash, a hang (-timeout), a leak, an
# allocation over -rss_limit_mb/-malloc_limit_mb or a failed property; the reproducer is left in
# build-fuzz/artifacts/.
#   fuzz/run.sh [SECONDS]              default 60
#   fuzz/run.sh 0 FILE...              just run the parser fuzzer on FILEs (e.g. a saved crash)
#   PPI_FUZZ_TARGET=cassandra fuzz/run.sh 0 FILE...   the same for another target
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
build="$root/build-fuzz"
cxx=${CXX_FUZZ:-clang++}

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DPPI_BUILD_TESTS=OFF -DPPI_BUILD_BENCH=OFF -DPPI_WERROR=ON >/dev/null
cmake --build "$build" --target ppi_parser_fuzzer ppi_cassandra_fuzzer ppi_history_fuzzer ppi_fsc_fuzzer
fuzzer="$build/fuzz/ppi_parser_fuzzer"

if [ "$seconds" = 0 ]; then
  shift
  exec "$build/fuzz/ppi_${PPI_FUZZ_TARGET:-parser}_fuzzer" "$@"
fi

corpus="$build/corpus"
mkdir -p "$corpus" "$build/artifacts"
# Seeds: every spec we have, good and bad (prefixed, as names repeat across folders).
for f in "$root"/examples/*.ppl "$root"/tests/lang/golden/*.ppl "$root"/tests/lang/golden/inc/*.ppl \
         "$root"/tests/lang/golden/bad/*.ppl "$root"/tests/lang/golden/bad/inc/*.ppl; do
  [ -f "$f" ] || continue
  rel=${f#"$root"/}
  cp "$f" "$corpus/seed_${rel//\//_}"
done

"$fuzzer" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -max_len=8192 \
          -dict="$root/fuzz/ppl.dict" -artifact_prefix="$build/artifacts/" -print_final_stats=1 "$corpus"

# The file readers. Their seeds are made by ppi itself (a Release build of the CLI in build/ when
# present, else the fuzz build's own), so the corpus needs nothing from outside the repository.
ppi_exe="$root/build/ppi"
[ -x "$ppi_exe" ] || { cmake --build "$build" --target ppi >/dev/null && ppi_exe="$build/ppi"; }
half=$(( seconds / 2 > 0 ? seconds / 2 : 1 ))
run_target() {  # NAME CORPUS
  "$build/fuzz/ppi_$1_fuzzer" -max_total_time="$half" -timeout=5 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
      -max_len=16384 -artifact_prefix="$build/artifacts/$1-" -print_final_stats=1 "$2"
}
pomdp="$build/corpus-pomdp" hist="$build/corpus-history" fsc="$build/corpus-fsc"
mkdir -p "$pomdp" "$hist" "$fsc"
for p in tiger network shuttle cheese; do "$ppi_exe" export "builtin:$p" > "$pomdp/seed_$p.POMDP" 2>/dev/null || true; done
"$ppi_exe" simulate builtin:tiger --episodes 5 --steps 6 -q --data "$hist/seed_tiger.jsonl" >/dev/null 2>&1 || true
"$ppi_exe" simulate builtin:network --episodes 3 --steps 5 -q --data "$hist/seed_network.jsonl" >/dev/null 2>&1 || true
"$ppi_exe" solve builtin:tiger --planner bpi --iterations 5 --episodes 5 -q --out "$build/seed-bpi" >/dev/null 2>&1 \
  && cp "$build/seed-bpi/policy.json" "$fsc/seed_tiger_bpi.json" || true
run_target cassandra "$pomdp"
run_target history "$hist"
run_target fsc "$fsc"
