#!/usr/bin/env bash
# Soak test (not in CI): the main job's crowd playback for a long time, with the process's
# resident memory sampled every second. Playback allocates nothing per step, so RSS must stay
# flat after the warm-up: the script fails when the last minute's peak exceeds the first
# minute's (after warm-up) by more than 1 MiB.
#
#   bash scripts/soak.sh [SECONDS=600] [CSV=build/soak/rss.csv] [niff2 demo options...]
#
# Builds build/release first when its niff2 is missing (NIFF2=path uses another build). The CSV has one line per second:
# elapsed seconds, VmRSS in KiB.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
csv=${2:-build/soak/rss.csv}
shift $(($# > 2 ? 2 : $#))
niff2=${NIFF2:-build/release/tools/niff2/niff2}  # NIFF2=path: another build of the tool
if [[ ! -x $niff2 ]]; then
  bash scripts/setup.sh
  cmake --preset release && cmake --build --preset release --target niff2
fi
mkdir -p "$(dirname "$csv")"
echo "seconds,rss_kib" >"$csv"

# Far more simulated steps than the wall-clock time allows (the demo runs as fast as it can);
# the loop below stops it.
"$niff2" demo --seconds 100000 --rate 60 --no-image "$@" >"${csv%.csv}.log" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null || true' EXIT
start=$(date +%s)
while kill -0 "$pid" 2>/dev/null; do
  now=$(($(date +%s) - start))
  ((now >= seconds)) && break
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [[ -n $rss ]] && echo "$now,$rss" >>"$csv"
  sleep 1
done
if ! kill -0 "$pid" 2>/dev/null; then
  echo "soak: niff2 demo ended early:" >&2
  cat "${csv%.csv}.log" >&2
  exit 1
fi
kill "$pid"
wait "$pid" 2>/dev/null || true
trap - EXIT

# First minute after a 10 s warm-up against the last minute.
awk -F, -v total="$seconds" '
  NR == 1 { next }
  { if (min == "" || $2 < min) min = $2; if ($2 > max) max = $2; n++ }
  $1 >= 10 && $1 < 70 && $2 > early { early = $2 }
  $1 >= total - 60 && $2 > late { late = $2 }
  END {
    printf "soak: %d samples over %d s; RSS min %.1f MiB, max %.1f MiB\n", n, total, min / 1024, max / 1024
    printf "soak: peak in the first minute after warm-up %.1f MiB, in the last minute %.1f MiB (growth %+d KiB)\n", early / 1024, late / 1024, late - early
    if (late - early > 1024) { print "soak: RSS grew by more than 1 MiB"; exit 1 }
    print "soak: flat"
  }' "$csv"
