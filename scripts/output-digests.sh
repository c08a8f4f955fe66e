#!/usr/bin/env bash
# SHA-256 digests of what the niff2 command prints and writes, so that a restructuring step can
# show it changed no result (issue 12, "Done when"). For every input file:
#   sample-fast       `niff2 sample` with the fast engine, run once per ISA this CPU has; every
#                     ISA must give the one recorded digest (results are bit-identical across ISAs)
#   sample-reference  `niff2 sample --engine reference`
#   validate-json     `niff2 validate --json`
#   roundtrip         the bytes `niff2 roundtrip` writes
# Each digest covers stdout, stderr and the exit code. The inputs are the real files in
# ../shared/samples and ../shared/thirdparty (skipped, with a message, when ../shared is absent),
# data/*.niff, and the seed corpus `niff2_gen_corpus DIR 100` writes (100 generated files, the
# demo scenes and malformed variants). Each is sampled at the same 20 frames.
#
#   bash scripts/output-digests.sh record NIFF2 GEN_CORPUS   # rewrite tests/output_digests.txt
#   bash scripts/output-digests.sh check  NIFF2 GEN_CORPUS   # compare; exit 1 on any difference
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:?record or check}
niff2=$(realpath "${2:?path to the niff2 binary}")
gen_corpus=$(realpath "${3:?path to niff2_gen_corpus}")
list=tests/output_digests.txt
shared=${NIFF2_SHARED_DIR:-$(realpath -m ../shared)}
frames=(-1 0 1 2 3 4 5 6 7 8 9 10 11 12 13.5 20 31 47.25 100 1000)
frame_args=()
for f in "${frames[@]}"; do frame_args+=(--frame "$f"); done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/generated"
"$gen_corpus" "$work/generated" 100 1 >/dev/null

# Every ISA this CPU runs (NIFF2_FORCE_ISA falls back, with a message, to the best one otherwise).
isas=(scalar)
flags=$(grep -m1 '^flags' /proc/cpuinfo 2>/dev/null || true)
[[ $flags == *" sse2"* ]] && isas+=(sse2)
[[ $flags == *" avx2"* && $flags == *" fma"* ]] && isas+=(avx2)
[[ $flags == *" avx512f"* && $flags == *" avx512dq"* ]] && isas+=(avx512)

# The digest of a command run in the input's own folder (so no absolute path reaches the output).
digest() {
  local dir=$1 scratch=$2
  shift 2
  local code=0
  (cd "$dir" && "$@" >"$scratch/out" 2>"$scratch/err") || code=$?
  { cat "$scratch/out"; echo "--stderr"; cat "$scratch/err"; echo "--exit $code"; } | sha256sum | cut -d' ' -f1
}

inputs=()  # "label<TAB>directory<TAB>file name"
add_dir() {
  local label=$1 dir=$2 f
  while IFS= read -r f; do inputs+=("$label/$f"$'\t'"$dir"$'\t'"$f"); done < <(
    cd "$dir" && find . -maxdepth 1 -type f ! -name '*.md' -printf '%f\n' | LC_ALL=C sort)
}
add_dir data data
add_dir generated "$work/generated"
if [[ -d $shared/samples ]]; then
  add_dir samples "$shared/samples"
  add_dir thirdparty "$shared/thirdparty/blend2niff"
elif [[ ${NIFF2_REQUIRE_SAMPLES:-0} == 1 ]]; then
  echo "output-digests: $shared/samples is missing and NIFF2_REQUIRE_SAMPLES=1" >&2
  exit 1
else
  echo "output-digests: SKIPPING the real files: $shared/samples is missing"
fi

# One input's four digest lines, into $work/res/<index> (inputs run two at a time).
digest_input() {
  local index=$1 label dir name isa d fast="" code rt scratch
  IFS=$'\t' read -r label dir name <<<"${inputs[$index]}"
  scratch=$work/run$index
  mkdir -p "$scratch"
  for isa in "${isas[@]}"; do
    d=$(NIFF2_FORCE_ISA=$isa digest "$dir" "$scratch" "$niff2" sample "$name" "${frame_args[@]}")
    if [[ -z $fast ]]; then
      fast=$d
    elif [[ $d != "$fast" ]]; then
      echo "output-digests: $label: sample with NIFF2_FORCE_ISA=$isa differs from ${isas[0]}" >&2
      echo "isa-mismatch" >"$scratch/failed"
    fi
  done
  {
    echo "$fast  sample-fast $label"
    echo "$(digest "$dir" "$scratch" "$niff2" sample "$name" "${frame_args[@]}" --engine reference)  sample-reference $label"
    echo "$(digest "$dir" "$scratch" "$niff2" validate --json "$name")  validate-json $label"
    code=0
    (cd "$dir" && "$niff2" roundtrip "$name" "$scratch/rt.out" >/dev/null 2>&1) || code=$?
    rt=$({ [[ -f $scratch/rt.out ]] && cat "$scratch/rt.out"; echo "--exit $code"; } | sha256sum | cut -d' ' -f1)
    echo "$rt  roundtrip $label"
  } >"$work/res/$(printf '%05d' "$index")"
}

mkdir -p "$work/res"
jobs_running=0
for index in "${!inputs[@]}"; do
  digest_input "$index" &
  if ((++jobs_running >= 2)); then
    wait -n
    ((jobs_running--))
  fi
done
wait
out=$work/digests
cat "$work/res"/* >"$out"
status=0
if compgen -G "$work/run*/failed" >/dev/null; then status=1; fi

case $mode in
  record)
    cp "$out" "$list"
    echo "output-digests: recorded $(wc -l <"$list") digests of ${#inputs[@]} inputs in $list (ISAs: ${isas[*]})"
    ;;
  check)
    # Only the lines this run could produce are compared (the real files may be absent).
    if [[ -d $shared/samples ]]; then
      expected=$(cat "$list")
    else
      expected=$(grep -vE ' (samples|thirdparty)/' "$list")
    fi
    if ! diff <(echo "$expected") "$out" >"$work/diff"; then
      echo "output-digests: outputs differ from $list (< recorded, > now):" >&2
      cat "$work/diff" >&2
      status=1
    fi
    echo "output-digests: compared $(wc -l <"$out") digests of ${#inputs[@]} inputs (ISAs: ${isas[*]})"
    ;;
  *)
    echo "output-digests: mode is record or check" >&2
    exit 2
    ;;
esac
exit $status
