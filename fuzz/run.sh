#!/usr/bin/env bash
# Builds the .ppl parser fuzzer with clang in build-fuzz/ and runs it for a bounded time on a
# corpus seeded from examples/ and tests/lang/golden/. Exits non-zero if libFuzzer finds a crash,
# a hang (-timeout), a leak or a failed property; the reproducer is left in build-fuzz/artifacts/.
#   fuzz/run.sh [SECONDS]        default 60
#   fuzz/run.sh 0 FILE...        just run the fuzzer on FILEs (e.g. a saved crash)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
build="$root/build-fuzz"
cxx=${CXX_FUZZ:-clang++}

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DPPI_BUILD_TESTS=OFF -DPPI_BUILD_BENCH=OFF -DPPI_WERROR=ON >/dev/null
cmake --build "$build" --target ppi_parser_fuzzer
fuzzer="$build/fuzz/ppi_parser_fuzzer"

if [ "$seconds" = 0 ]; then
  shift
  exec "$fuzzer" "$@"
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
