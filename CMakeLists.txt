cmake_minimum_required(VERSION 3.21) # PROJECT_IS_TOP_LEVEL
project(niff2 VERSION 0.1.0 LANGUAGES CXX)

if(PROJECT_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
endif()

option(NIFF2_BUILD_TESTS "Build GoogleTest tests" ${PROJECT_IS_TOP_LEVEL})
option(NIFF2_BUILD_BENCH "Build Google Benchmark binaries" ${PROJECT_IS_TOP_LEVEL})
option(NIFF2_BUILD_TOOLS "Build the niff2 command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(NIFF2_BUILD_FUZZ "Build libFuzzer targets (Clang only; separate build tree)" OFF)
option(NIFF2_SANITIZE "ASan+UBSan on everything in this tree" OFF)
option(NIFF2_WERROR "Treat compiler warnings as errors" OFF)

find_package(xsimd 8.1 REQUIRED)
if(TARGET xsimd AND NOT TARGET xtl) # Debian xsimd 8.1 links a non-existent -lxtl
  set_property(TARGET xsimd PROPERTY INTERFACE_LINK_LIBRARIES "")
endif()
find_package(TBB 2021 REQUIRED)

if(NIFF2_SANITIZE OR NIFF2_BUILD_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(NIFF2_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "NIFF2_BUILD_FUZZ needs Clang: use the 'fuzz' preset (clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Warnings for our own targets only (never for consumers).
add_library(niff2_warnings INTERFACE)
target_compile_options(niff2_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                -Wno-sign-conversion $<$<BOOL:${NIFF2_WERROR}>:-Werror>)

# --- the library ------------------------------------------------------------------------------
# Each room of engine/ lists its own sources in sources.cmake (baseline TUs before per-ISA TUs,
# see docs/isa-dispatch.md for why the order matters).
set(NIFF2_ENGINE_SOURCES "")
set(NIFF2_ENGINE_ISA_SOURCES "")
foreach(room format scene reference compile kernels crowd)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/engine/${room}/sources.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/engine/${room}/sources.cmake)
  endif()
endforeach()

add_library(niff2_engine STATIC ${NIFF2_ENGINE_SOURCES} ${NIFF2_ENGINE_ISA_SOURCES})
add_library(niff2::engine ALIAS niff2_engine)
set_target_properties(niff2_engine PROPERTIES EXPORT_NAME engine POSITION_INDEPENDENT_CODE ON)
target_compile_features(niff2_engine PUBLIC cxx_std_20)
target_include_directories(niff2_engine
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/engine)
target_link_libraries(niff2_engine PRIVATE $<BUILD_INTERFACE:xsimd> $<BUILD_INTERFACE:niff2_warnings>
                                           TBB::tbb)
# Per-ISA compile flags: set here because set_source_files_properties is directory-scoped.
foreach(src ${NIFF2_ENGINE_ISA_SOURCES})
  if(src MATCHES "_avx512\\.cpp$")
    set_source_files_properties(${src} PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx2;-mfma")
  elseif(src MATCHES "_avx2\\.cpp$")
    set_source_files_properties(${src} PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  endif()
endforeach()
# One floating-point contraction policy everywhere: no fused multiply-add, so that every ISA
# path (and the compiler's own choices) round identically.
target_compile_options(niff2_engine PRIVATE -ffp-contract=off)

# Helpers shared by tests, fuzz targets, benchmarks and the CLI (model builders, generators).
file(GLOB NIFF2_TESTLIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/testlib/*.cpp)
add_library(niff2_testlib STATIC ${NIFF2_TESTLIB_SOURCES})
target_include_directories(niff2_testlib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/testlib)
target_link_libraries(niff2_testlib PUBLIC niff2::engine PRIVATE niff2_warnings)
get_filename_component(NIFF2_SHARED_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(niff2_testlib PRIVATE NIFF2_SHARED_DIR="${NIFF2_SHARED_DIR}")

if(NIFF2_BUILD_TOOLS)
  add_subdirectory(tools/niff2)
endif()
if(NIFF2_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NIFF2_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(NIFF2_BUILD_FUZZ OR NIFF2_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()
