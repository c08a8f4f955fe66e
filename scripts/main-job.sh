#!/usr/bin/env bash
# Set-up, release build, and the main job: generate the project's own NIFF2 sample, then
# summarise and validate it. (Crowd playback replaces this once the fast engine lands.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target niff2
mkdir -p build/out
niff2=build/release/tools/niff2/niff2
"$niff2" make-sample build/out/demo.niff
"$niff2" info build/out/demo.niff
"$niff2" validate build/out/demo.niff
