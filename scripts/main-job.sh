#!/usr/bin/env bash
# Set-up, release build, and the main job: crowd playback of the bundled walking biped
# (data/biped.niff, made by `niff2 make-biped`) — 4,096 instances at distinct phases and speeds,
# looped, 10 s at 60 steps/s — printing the ISA, per-step cost, throughput and memory, and
# drawing the crowd's last step into build/out/crowd.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target niff2
mkdir -p build/out
build/release/tools/niff2/niff2 demo --out build/out/crowd.png "$@"
