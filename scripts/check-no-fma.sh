#!/bin/sh
# No fused multiply-add in the engine's objects (docs/isa-dispatch.md "Why the results are bitwise
# identical"): a fused a*b + c rounds once where the scalar path rounds twice, so one FMA on one
# ISA breaks bitwise identity. The build uses -ffp-contract=off and the kernels never call
# xsimd::fma; this checks the machine code itself.
#
#   scripts/check-no-fma.sh OBJECT...     (ctest niff2_no_fma passes every niff2_engine object)
set -eu
status=0
for obj in "$@"; do
  found=$(objdump -d --no-show-raw-insn "$obj" | grep -E '	v?fn?m(add|sub)[0-9a-z]*' | head -n 3 || true)
  if [ -n "$found" ]; then
    echo "FMA in $obj:"
    echo "$found"
    status=1
  fi
done
[ "$status" -eq 0 ] && echo "check-no-fma: no fused multiply-add in $# objects"
exit "$status"
