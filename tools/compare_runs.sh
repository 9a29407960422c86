#!/usr/bin/env bash
# Runs the same specs with two ppi executables and compares the run directories byte for byte:
# every file of each run (curves, summaries, tables, traces, weights, samples), except what
# records when and how long (run.json's clock fields, checkpoint timings) and the plots and HTML
# report (they embed the same numbers as the files compared, and gnuplot output may carry dates).
#
#   tools/compare_runs.sh OLD_PPI NEW_PPI [SPEC ...] [-- ppi infer options ...]
#
# Without specs it runs the fixed set below: short paper-protocol runs of every approach on the
# problems whose plans differ most (a 2-state and a 12-state world model, controllers and
# value functions, expert data). Exit status 0 when every pair of run directories is the same.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: tools/compare_runs.sh OLD_PPI NEW_PPI [SPEC ...] [-- ppi infer options ...]" >&2
  exit 2
fi
old=$1 new=$2
shift 2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
specs=() opts=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do specs+=("$1"); shift; done
[ $# -gt 0 ] && shift && opts=("$@")
if [ ${#specs[@]} -eq 0 ]; then
  specs=("$root/examples/tiger_short.ppl" "$root/examples/ipomdp_network.ppl" "$root/examples/weighted_plan_shuttle.ppl"
         "$root/examples/weighted_policy_tiger.ppl" "$root/examples/em_tiger.ppl" "$root/examples/tiger.ppl")
  [ ${#opts[@]} -eq 0 ] && opts=(--trials 1 --set experiment.iterations=400)
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0
# run.json without the fields that record the clock, the command line and the executable.
strip_run_json() {
  grep -v -E '"(started|finished|command_line|ppi_version|resumes|threads|time_limit)"|"(inference|planning|test_episodes|total)": [-0-9.e+]+,?$' "$1"
}
for spec in "${specs[@]}"; do
  name=$(basename "$spec" .ppl)
  for side in old new; do
    exe=$old
    [ $side = new ] && exe=$new
    start=$(date +%s.%N)
    "$exe" infer "$spec" --seed 1 --out "$work/$side/$name" -q "${opts[@]}" >"$work/$side-$name.log" 2>&1 ||
      { echo "$name: $side run failed:"; cat "$work/$side-$name.log"; status=1; }
    printf '%-28s %s %6.1f s\n' "$name" "$side" "$(echo "$(date +%s.%N) - $start" | bc)"
  done
  a=$work/old/$name b=$work/new/$name
  if diff -r -q -x checkpoint -x run.json -x '*.png' -x '*.svg' -x '*.html' "$a" "$b" >/dev/null &&
     diff -q <(strip_run_json "$a/run.json") <(strip_run_json "$b/run.json") >/dev/null; then
    echo "$name: identical"
  else
    echo "$name: DIFFERENT"
    diff -r -x checkpoint -x run.json -x '*.png' -x '*.svg' -x '*.html' "$a" "$b" | head -20 || true
    diff <(strip_run_json "$a/run.json") <(strip_run_json "$b/run.json") | head -10 || true
    status=1
  fi
done
exit $status
