#!/usr/bin/env bash
# Builds and runs tests/consumer, a tiny engine that uses niff2 the way other projects do, and
# checks what it prints and how it was compiled (docs/packaging.md).
#
#   bash scripts/check-consumer.sh package      BUILD_DIR PREFIX   # find_package(niff2) from PREFIX
#   bash scripts/check-consumer.sh fetchcontent BUILD_DIR          # FetchContent, SOURCE_DIR = this checkout
#   bash scripts/check-consumer.sh subdirectory BUILD_DIR          # add_subdirectory(this checkout)
#
# Checks: the consumer builds with -Wall -Wextra -Wpedantic -Werror; its compile commands carry no
# xsimd include directory, no TBB include directory and no -m flag; the installed headers (package
# mode) include neither xsimd nor TBB, the package's CMake files name neither tinygltf nor
# nlohmann-json, and niff2::import is installed with its header or not at all; the program prints
# the expected poses and exits 0.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:?mode: package, fetchcontent or subdirectory}
build=${2:?build directory}
fail() { echo "check-consumer ($mode): FAILED: $*" >&2; exit 1; }

args=(-S tests/consumer -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
      -DCMAKE_EXPORT_COMPILE_COMMANDS=ON -DNIFF2_CONSUMER_MODE="$mode")
case $mode in
  package)
    prefix=${3:?install prefix}
    prefix=$(cd "$prefix" && pwd)
    for f in include/niff2/export.hpp lib/cmake/niff2/niff2Config.cmake \
             lib/cmake/niff2/niff2ConfigVersion.cmake lib/cmake/niff2/niff2Targets.cmake; do
      [[ -f $prefix/$f ]] || fail "$prefix/$f was not installed"
    done
    ls "$prefix"/lib/libniff2_engine.* >/dev/null 2>&1 || fail "no libniff2_engine in $prefix/lib"
    if grep -nE '#\s*include\s*[<"](xsimd|tbb|oneapi)/' "$prefix"/include/niff2/*.hpp; then
      fail "an installed public header includes xsimd or TBB"
    fi
    # niff2::engine needs nothing of glTF; niff2::import comes with its header, or not at all.
    if grep -nE 'tinygltf|nlohmann' "$prefix"/lib/cmake/niff2/*.cmake | grep -vE '^[^:]+:[0-9]+: *#'; then
      fail "the CMake package names tinygltf or nlohmann-json"
    fi
    if [[ -f $prefix/lib/libniff2_import.a ]]; then
      grep -q 'add_library(niff2::import ' "$prefix"/lib/cmake/niff2/niff2Targets.cmake ||
        fail "libniff2_import.a installed without the niff2::import target"
      [[ -f $prefix/include/niff2/gltf_import.hpp ]] || fail "niff2::import without gltf_import.hpp"
    else
      [[ ! -e $prefix/include/niff2/gltf_import.hpp ]] || fail "gltf_import.hpp without niff2::import"
    fi
    args+=(-DCMAKE_PREFIX_PATH="$prefix")
    ;;
  fetchcontent | subdirectory) args+=(-DNIFF2_CHECKOUT="$PWD") ;;
  *) fail "unknown mode" ;;
esac

rm -rf "$build"
cmake "${args[@]}"
cmake --build "$build" -j 2

# The consumer's own compile line: only niff2's include directory, no xsimd, no -m flag.
line=$(grep '"command"' "$build/compile_commands.json" | grep 'tests/consumer/main.cpp') ||
  fail "no compile command for tests/consumer/main.cpp"
echo "consumer compile command: $line"
if grep -qE 'xsimd|/tbb|oneapi' <<<"$line"; then fail "xsimd or TBB on the consumer's compile line"; fi
if grep -qE '(^|[ "])-m[a-z0-9]' <<<"$line"; then fail "a -m flag on the consumer's compile line"; fi

out=$("$build/consumer")
echo "$out"
expected=(
  "niff2 consumer: wrote 1088 bytes, read back, rewrite identical: yes"
  "validate: 0 format diagnostics, 0 scene diagnostics, 2 nodes"
  "frame 5: root at 5 10 15"
  "frame 5: child at 4 10 15"
)
for e in "${expected[@]}"; do
  grep -qxF "$e" <<<"$out" || fail "expected the line: $e"
done
echo "check-consumer ($mode): OK"
