#!/usr/bin/env bash
# Installs the Debian 12 packages niff2 needs to build, test and fuzz, when they are missing.
# Runs `apt-get update` once, and only when something must be installed.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config
  libxsimd-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libtinygltf-dev libstb-dev
  libxxhash-dev  # XXH3: the checksum of compiled-clip files
  clang-14 libclang-rt-14-dev clang-format-14 qemu-user
  curl xz-utils  # scripts/tsan.sh fetches Debian's oneTBB source
  python3  # tests/tools/cli: the JSON checks (sample against reference, UTF-8 escapes)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update
  $sudo apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi
