#!/usr/bin/env bash
# Runs the shell blocks of Markdown files exactly as written (the conventions are in
# docs/contributing.md, "Commands in the docs are tested"):
#   * a block fenced ```sh is run; ```console, ```text, ```json, ... are shown, not run;
#     ```bash / ```shell / ```zsh are refused (say ```sh to run it, ```console to only show it);
#   * comment lines directly before the fence change that:
#       <!-- doc-test: skip (reason) -->    not run (e.g. setup commands that install packages)
#       <!-- doc-test: requires CMD... -->  skipped, saying so, when a CMD is not on PATH
#       <!-- doc-test: timeout SECONDS -->  the block's time limit instead of the default
#   * each block runs alone with `bash -euo pipefail`, in a fresh temporary directory laid out like
#     a checkout: build -> the build directory under test; examples, docs, tools, tests -> the
#     source tree; ../shared -> the real ../shared when it exists. `ppi` on PATH is build/ppi,
#     HOME is a fresh directory of its own, PPI_PROBLEM_PATH is unset.
#
#   tools/doc_test.sh [--build DIR] [--timeout SECONDS] [--time-factor N] [--keep] [--list] FILE.md...
#
# --build defaults to build/ of the source tree, --timeout to 120 s; --time-factor multiplies every
# time limit (ctest passes 5 in a sanitizer build, where ppi runs several times slower). --list
# prints what would be run without running it. A failing block is reported as FILE:LINE with the
# block and its output, and its directory is kept (always kept with --keep). Exit status 1 when
# any block fails or a file breaks the conventions, 0 otherwise.
set -uo pipefail

src=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd -P)
build="$src/build"
default_timeout=120
time_factor=1
keep=0
list=0
files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --timeout) default_timeout=$2; shift 2 ;;
    --time-factor) time_factor=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --list) list=1; shift ;;
    -h|--help) sed -n '2,24p' "${BASH_SOURCE[0]}"; exit 0 ;;
    -*) echo "doc_test: unknown option $1" >&2; exit 2 ;;
    *) files+=("$1"); shift ;;
  esac
done
[ ${#files[@]} -gt 0 ] || { echo "usage: tools/doc_test.sh [--build DIR] [--timeout S] [--time-factor N] [--keep] [--list] FILE.md..." >&2; exit 2; }
[[ "$default_timeout" =~ ^[0-9]+$ && "$time_factor" =~ ^[1-9][0-9]*$ ]] || { echo "doc_test: --timeout and --time-factor take whole numbers" >&2; exit 2; }
if [ "$list" -eq 0 ]; then
  build=$(cd "$build" 2>/dev/null && pwd -P) || { echo "doc_test: no build directory $build" >&2; exit 2; }
  [ -x "$build/ppi" ] || { echo "doc_test: $build/ppi is missing (build the ppi target first)" >&2; exit 2; }
fi
shared=""
[ -d "$src/../shared" ] && shared=$(cd "$src/../shared" && pwd -P)

ran=0 skipped=0 failed=0
work=$(mktemp -d "${TMPDIR:-/tmp}/ppi-doc-test.XXXXXX")
trap 'rm -rf "$work"' EXIT

problem() {  # where, message: a file that breaks the conventions
  echo "$1: error: $2"
  failed=$((failed + 1))
}

run_block() {  # where, script file, time limit
  local where=$1 script=$2 limit=$3 dir status start elapsed
  dir=$(mktemp -d "${TMPDIR:-/tmp}/ppi-doc.XXXXXX")
  mkdir "$dir/ppi" "$dir/home" "$dir/bin"
  ln -s "$build" "$dir/ppi/build"
  local d
  for d in examples docs tools tests; do ln -s "$src/$d" "$dir/ppi/$d"; done
  [ -n "$shared" ] && ln -s "$shared" "$dir/shared"
  ln -s "$build/ppi" "$dir/bin/ppi"
  start=$(date +%s.%N)
  (
    cd "$dir/ppi" || exit 125
    unset PPI_PROBLEM_PATH
    export HOME="$dir/home" PATH="$dir/bin:$PATH"
    # Compilers run through ccache when it is installed; the base directory makes the cache hit
    # across the fresh directories of successive runs.
    if command -v ccache >/dev/null && [ -z "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ]; then
      export CMAKE_CXX_COMPILER_LAUNCHER=ccache CCACHE_BASEDIR="$dir"
    fi
    exec timeout -k 10 "$limit" bash -euo pipefail "$script"
  ) </dev/null >"$dir/output" 2>&1
  status=$?
  elapsed=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  if [ "$status" -eq 0 ]; then
    echo "$where: ok (${elapsed} s)"
    ran=$((ran + 1))
    if [ "$keep" -eq 1 ]; then echo "  kept in $dir"; else rm -rf "$dir"; fi
    return
  fi
  failed=$((failed + 1))
  if [ "$status" -eq 124 ] || [ "$status" -eq 137 ]; then
    echo "$where: error: the block timed out after $limit s (raise it with <!-- doc-test: timeout SECONDS -->)"
  else
    echo "$where: error: the block exited with status $status"
  fi
  echo "---- the block"
  sed 's/^/  | /' "$script"
  echo "---- its output (stdout and stderr; the last 200 lines)"
  tail -n 200 "$dir/output" | sed 's/^/  > /'
  echo "---- kept in $dir"
}

finish_block() {  # file, line, lang, directives (newline-separated), script
  local file=$1 line=$2 lang=$3 directives=$4 script=$5
  local where="$file:$line" limit=$default_timeout skip="" d cmd
  case "$lang" in
    sh) ;;
    bash|shell|zsh|shell-session)
      problem "$where" "a block fenced \`\`\`$lang is neither run nor clearly shown: fence it \`\`\`sh to run it or \`\`\`console to only show it"
      return ;;
    *)
      [ -n "$directives" ] && problem "$where" "a doc-test comment before a block that is not \`\`\`sh"
      return ;;
  esac
  while IFS= read -r d; do
    [ -n "$d" ] || continue
    if [[ "$d" =~ ^skip\ \((.+)\)$ ]]; then
      skip=${BASH_REMATCH[1]}
    elif [[ "$d" =~ ^timeout\ ([0-9]+)$ ]]; then
      limit=${BASH_REMATCH[1]}
    elif [[ "$d" =~ ^requires\ (.+)$ ]]; then
      for cmd in ${BASH_REMATCH[1]}; do
        command -v "$cmd" >/dev/null || skip="needs $cmd, which is not installed"
      done
    else
      problem "$where" "unknown doc-test comment '$d' (skip (reason), requires CMD..., timeout SECONDS)"
      return
    fi
  done <<<"$directives"
  limit=$((limit * time_factor))
  if [ -n "$skip" ]; then
    echo "$where: skipped ($skip)"
    skipped=$((skipped + 1))
  elif [ "$list" -eq 1 ]; then
    echo "$where: run (time limit $limit s)"
    sed 's/^/  | /' "$script"
  else
    run_block "$where" "$script" "$limit"
  fi
}

for f in "${files[@]}"; do
  path=$f
  [ -f "$path" ] || path="$src/$f"
  [ -f "$path" ] || { problem "$f" "no such file"; continue; }
  shown=$f
  resolved="$(cd "$(dirname "$path")" && pwd -P)/$(basename "$path")"
  case "$resolved" in
    "$src"/*) shown=${resolved#"$src"/} ;;
  esac
  n=0 in_block=0 fence_len=0 lang="" start=0 directives="" directives_line=0 script=""
  while IFS= read -r text || [ -n "$text" ]; do
    n=$((n + 1))
    if [ "$in_block" -eq 1 ]; then
      if [[ "$text" =~ ^\ {0,3}(\`{3,})[[:space:]]*$ ]] && [ ${#BASH_REMATCH[1]} -ge "$fence_len" ]; then
        in_block=0
        finish_block "$shown" "$start" "$lang" "$directives" "$script"
        directives=""
      else
        printf '%s\n' "$text" >>"$script"
      fi
      continue
    fi
    if [[ "$text" =~ ^\ {0,3}(\`{3,})[[:space:]]*([^[:space:]\`]*) ]]; then
      in_block=1 fence_len=${#BASH_REMATCH[1]} lang=${BASH_REMATCH[2]} start=$n
      script="$work/block.$n.sh"
      : >"$script"
      continue
    fi
    if [[ "$text" =~ ^\<!--\ doc-test:\ (.*[^[:space:]])[[:space:]]*--\>[[:space:]]*$ ]]; then
      directives+="${BASH_REMATCH[1]}"$'\n'
      directives_line=$n
      continue
    fi
    if [ -n "$directives" ]; then
      problem "$shown:$directives_line" "a doc-test comment must come right before a fenced block"
      directives=""
    fi
  done <"$path"
  [ "$in_block" -eq 1 ] && problem "$shown:$start" "the block is never closed"
  [ -n "$directives" ] && problem "$shown:$directives_line" "a doc-test comment must come right before a fenced block"
done

echo "doc_test: $ran block(s) ran, $skipped skipped, $failed failed"
[ "$failed" -eq 0 ]
