#!/usr/bin/env bash
# Set-up, release build, and the whole test suite (unit and sample tests, fuzz corpus replays,
# and the suite again under qemu on Nehalem (SSE2) and Haswell (AVX2) CPUs).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --workflow --preset ci-release
