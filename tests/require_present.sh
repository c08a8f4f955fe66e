#!/bin/sh
# require_present.sh <variable> <what> [<path>...]: a ctest that makes a missing prerequisite of
# the suite visible. Every path present: exit 0. One absent (or no path, for a tool that was not
# found): without <variable>=1 in the environment the test is reported as skipped (exit 77, ctest
# SKIP_RETURN_CODE) with a message saying what does not run; with it (.ci/run sets
# NIFF2_REQUIRE_QEMU=1 always, since it installs qemu-user, and NIFF2_REQUIRE_SAMPLES=1 when
# ../shared/samples is beside the clone) it fails, so CI cannot go green without them.
variable=$1
what=$2
shift 2
missing=
[ $# -eq 0 ] && missing="not found"
for path in "$@"; do
  [ -e "$path" ] || missing="${missing:+$missing, }$path"
done
if [ -z "$missing" ]; then
  echo "$what: present ($*)"
  exit 0
fi
if [ "$(printenv "$variable")" = 1 ]; then
  echo "error: $what is missing ($missing), and $variable=1 requires it" >&2
  exit 1
fi
echo "skipped: $what is missing ($missing); the tests that need it do not run" >&2
exit 77
