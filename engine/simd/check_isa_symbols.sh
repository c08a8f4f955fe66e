#!/bin/sh
# ODR leak check for per-ISA object files (docs/isa-dispatch.md, "The ODR rule").
#
#   engine/simd/check_isa_symbols.sh \
#     build/<tree>/CMakeFiles/niff2_simd_*.dir/engine/simd/*/implementation.cpp.o
#
# A weak symbol (inline function, template instantiation) defined in a TU compiled with -mavx2
# or -mavx512f is shared with every other TU that defines it, and the linker keeps one copy. If
# that copy contains AVX instructions and the symbol is not specific to the TU's arch, baseline
# code may end up calling it and die with SIGILL on an older CPU. This script lists, for each
# object (its ISA read from its path: .../avx2/..., .../avx512/...), the weak code symbols whose
# name does not mention an xsimd arch of that TU and whose code uses VEX/EVEX instructions
# (ymm/zmm/mask registers or v-prefixed mnemonics). It exits 1 if there is any. Run it on Debug
# (-O0) objects too: that is where inline functions are emitted.
set -eu
status=0
for obj in "$@"; do
  case "$obj" in
    *avx512*) tag='xsimd::avx512[a-z]*|xsimd::avx2|xsimd::avx>|xsimd::fma3|simd_avx512_bool_register|xsimd::sse[0-9_]*' ;;
    *avx2*) tag='xsimd::avx2|xsimd::avx>|xsimd::fma3|xsimd::sse[0-9_]*' ;;
    *) continue ;;  # baseline objects cannot leak AVX code
  esac
  nm -C --defined-only "$obj" | awk '$2 == "W" { $1 = ""; $2 = ""; sub(/^  /, ""); print }' |
    grep -Ev "$tag|anonymous namespace" | sort -u > "${TMPDIR:-/tmp}/niff2_weak.$$" || true
  while IFS= read -r sym; do
    [ -n "$sym" ] || continue
    if objdump -d --no-show-raw-insn -C "$obj" |
        awk -v s="<$sym>:" 'index($0, s) { on = 1; next } /^[0-9a-f]+ <.*>:$/ { on = 0 } on' |
        grep -Eq '%[yz]mm|%k[0-7]|	v[a-z]'; then
      echo "LEAK $obj: $sym uses AVX instructions"
      status=1
    fi
  done < "${TMPDIR:-/tmp}/niff2_weak.$$"
  rm -f "${TMPDIR:-/tmp}/niff2_weak.$$"
done
[ "$status" -eq 0 ] && echo "check_isa_symbols: no AVX code in shared weak symbols ($# objects)"
exit "$status"
