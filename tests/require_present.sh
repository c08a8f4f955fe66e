#!/bin/sh
# require_present.sh <what> [<path>...]: a ctest that makes a missing prerequisite of the suite
# visible. Every path present: exit 0. One absent (or no path, for a tool that was not found):
# without NIFF2_REQUIRE_SAMPLES the test is reported as skipped (exit 77, ctest
# SKIP_RETURN_CODE) with a message saying what does not run; with NIFF2_REQUIRE_SAMPLES=1 (set
# by .ci/run) it fails, so CI cannot go green without the real files or the qemu runs.
what=$1
shift
missing=
[ $# -eq 0 ] && missing="not found"
for path in "$@"; do
  [ -e "$path" ] || missing="${missing:+$missing, }$path"
done
if [ -z "$missing" ]; then
  echo "$what: present ($*)"
  exit 0
fi
if [ "${NIFF2_REQUIRE_SAMPLES:-0}" = 1 ]; then
  echo "error: $what is missing ($missing), and NIFF2_REQUIRE_SAMPLES=1 requires it" >&2
  exit 1
fi
echo "skipped: $what is missing ($missing); the tests that need it do not run" >&2
exit 77
