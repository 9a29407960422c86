#!/usr/bin/env bash
# Checks tools/doc_test.sh on tests/docs/fixture.md: what runs, what is skipped, and that failures,
# time-outs and broken conventions are reported as FILE:LINE.   doc_test_check.sh BUILD_DIR
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)
src=$(cd "$here/../.." && pwd -P)
out=$(bash "$src/tools/doc_test.sh" --build "$1" tests/docs/fixture.md 2>&1)
status=$?
echo "$out"
fail=0
expect() {
  if ! grep -qF -- "$1" <<<"$out"; then
    echo "doc_test_check: expected a line with: $1"
    fail=1
  fi
}
[ "$status" -eq 1 ] || { echo "doc_test_check: expected exit status 1, not $status"; fail=1; }
expect "tests/docs/fixture.md:5: ok"
expect "tests/docs/fixture.md:30: skipped (fixture: skipped on purpose)"
expect "tests/docs/fixture.md:35: skipped (needs no-such-command-ppi-fixture, which is not installed)"
expect "tests/docs/fixture.md:41: error: the block exited with status 3"
expect "  > to stdout"
expect "  > to stderr"
expect "tests/docs/fixture.md:49: error: the block exited with status 1"
expect "tests/docs/fixture.md:56: error: the block timed out after 1 s"
expect "tests/docs/fixture.md:62: error: a block fenced \`\`\`bash is neither run nor clearly shown"
expect "tests/docs/fixture.md:67: error: unknown doc-test comment 'sometimes'"
expect "tests/docs/fixture.md:71: error: a doc-test comment must come right before a fenced block"
expect "doc_test: 1 block(s) ran, 2 skipped, 6 failed"
[ "$(grep -c ': ok\|: error:\|: skipped' <<<"$out")" -eq 9 ] || { echo "doc_test_check: expected 9 block reports"; fail=1; }
# The blocks write into their own directories, never into the source tree; failing blocks'
# directories are kept for a look, and removed here.
[ ! -e "$src/written_by_the_fixture.txt" ] || { echo "doc_test_check: a block wrote into the source tree"; fail=1; }
for d in $(sed -n 's/^---- kept in //p' <<<"$out"); do
  case "$d" in "${TMPDIR:-/tmp}"/ppi-doc.*) rm -rf "$d" ;; esac
done
[ "$fail" -eq 0 ] && echo "doc_test_check: OK"
exit "$fail"
