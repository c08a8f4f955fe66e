#!/usr/bin/env bash
# ThreadSanitizer tree (preset tsan): the concurrency tests (tests/crowd/threads_test.cpp, and the
# Crowd, Evaluator, CrowdWorldStores, EngineAllocations and HugePages suites) with every library
# instrumented.
#
# TSan sees synchronisation only in instrumented code. Debian's libtbb.so is not instrumented,
# so its task hand-offs (atomics inside the library) look like data races in TBB's own headers.
# This script therefore builds Debian's own oneTBB source, the version libtbb-dev installs,
# checked against the SHA-256 in Debian's Sources index, with TBB_SANITIZE=thread (about 30 s),
# and points the tsan preset at it. docs/hardening.md has the details.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

version=2021.8.0
sha256=7e9111b8bb59c8800bf6d0b06afe7b0891937443d2dae1ee1101c8e2ede6a7ef
installed=$(dpkg-query -W -f='${Version}' libtbb-dev)
if [[ $installed != "$version"* ]]; then
  echo "tsan.sh: libtbb-dev is $installed, this script builds oneTBB $version: update it" >&2
  exit 1
fi

tbb=$PWD/build/tbb-tsan
if [[ ! -f $tbb/install/lib/cmake/TBB/TBBConfig.cmake ]]; then
  rm -rf "$tbb" && mkdir -p "$tbb"
  curl -fsSL -o "$tbb/onetbb.tar.xz" \
    "http://deb.debian.org/debian/pool/main/o/onetbb/onetbb_${version}.orig.tar.xz"
  echo "$sha256  $tbb/onetbb.tar.xz" | sha256sum -c -
  tar -C "$tbb" -xf "$tbb/onetbb.tar.xz"
  cmake -S "$tbb/oneTBB-$version" -B "$tbb/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF \
    -DTBBMALLOC_BUILD=OFF -DCMAKE_INSTALL_PREFIX="$tbb/install"
  cmake --build "$tbb/build"
  cmake --install "$tbb/build"
fi

cmake --preset tsan -DTBB_DIR="$tbb/install/lib/cmake/TBB"
cmake --build --preset tsan
ctest --preset tsan
