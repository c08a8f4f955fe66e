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
# glTF import is offline code: its own library (niff2::import), never part of niff2::engine, so
# an engine that links the runtime needs neither tinygltf nor nlohmann-json.
option(NIFF2_IMPORT "Build niff2::import, the glTF importer (needs tinygltf, nlohmann-json)"
       ${NIFF2_BUILD_TOOLS})
option(NIFF2_BUILD_FUZZ "Build libFuzzer targets (Clang only; separate build tree)" OFF)
option(NIFF2_SANITIZE "ASan+UBSan on everything in this tree" OFF)
option(NIFF2_SANITIZE_THREAD "ThreadSanitizer on everything in this tree" OFF)
# UBSan alone: the sanitizer tree the qemu runs use (ASan's shadow memory exhausts qemu-user).
option(NIFF2_SANITIZE_UNDEFINED "UBSan (without ASan) on everything in this tree" OFF)
option(NIFF2_WERROR "Treat compiler warnings as errors" OFF)
# Packaging (docs/packaging.md). NIFF2_SHARED follows BUILD_SHARED_LIBS on the first configure.
option(NIFF2_SHARED "Build niff2::engine as a shared library (hidden visibility, NIFF2_API exports)"
       ${BUILD_SHARED_LIBS})
option(NIFF2_INSTALL "Generate install rules: headers, libraries, CMake package niff2::engine"
       ${PROJECT_IS_TOP_LEVEL})
if(NIFF2_BUILD_TOOLS AND NOT NIFF2_IMPORT)
  message(FATAL_ERROR "NIFF2_BUILD_TOOLS needs NIFF2_IMPORT (niff2 import-gltf): set both or neither")
endif()

include(GNUInstallDirs)
include(GenerateExportHeader)

find_package(xsimd 8.1 REQUIRED)
if(TARGET xsimd AND NOT TARGET xtl) # Debian xsimd 8.1 links a non-existent -lxtl
  set_property(TARGET xsimd PROPERTY INTERFACE_LINK_LIBRARIES "")
endif()
find_package(TBB 2021 REQUIRED)
# XXH3-64 (Debian libxxhash-dev): the checksum of compiled-clip files (engine/compile/clip_file.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# Its x86 dispatcher (xxh_x86dispatch.h, in Debian's build): the same XXH3 on AVX2 or AVX-512.
include(CheckSymbolExists)
set(CMAKE_REQUIRED_INCLUDES ${XXHASH_INCLUDE_DIRS})
set(CMAKE_REQUIRED_LIBRARIES ${XXHASH_LINK_LIBRARIES})
check_symbol_exists(XXH3_64bits_dispatch "xxh_x86dispatch.h" NIFF2_HAVE_XXH3_DISPATCH)
unset(CMAKE_REQUIRED_INCLUDES)
unset(CMAKE_REQUIRED_LIBRARIES)

if(NIFF2_SANITIZE OR NIFF2_BUILD_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(NIFF2_SANITIZE_UNDEFINED AND NOT NIFF2_SANITIZE AND NOT NIFF2_BUILD_FUZZ)
  add_compile_options(-fsanitize=undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                      -g)
  add_link_options(-fsanitize=undefined)
endif()
if(NIFF2_SANITIZE_THREAD)
  if(NIFF2_SANITIZE OR NIFF2_BUILD_FUZZ)
    message(FATAL_ERROR "NIFF2_SANITIZE_THREAD cannot be combined with ASan (NIFF2_SANITIZE, fuzz)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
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

# --- the runtime library ----------------------------------------------------------------------
# Each room of engine/ lists its own sources in sources.cmake; engine/simd/ also names its
# per-ISA folders and their flags (NIFF2_SIMD_IMPLEMENTATIONS, NIFF2_SIMD_FLAGS_<isa>).
set(NIFF2_ENGINE_SOURCES "")
foreach(room format scene reference compile kernels crowd simd)
  include(${CMAKE_CURRENT_SOURCE_DIR}/engine/${room}/sources.cmake)
endforeach()

# Static (default): niff2_engine is the library, niff2::engine its alias. Shared (NIFF2_SHARED):
# niff2_engine is an OBJECT library (the sources compile once) whose objects make both
# niff2_engine_shared (libniff2_engine.so, exported as niff2::engine) and niff2_engine_internal
# (a static archive of the same objects, never installed) for the in-tree white-box targets
# (anything with engine/ on its include path: tests, benchmarks, fuzz replays), which call engine
# internals the .so hides. niff2::engine is then niff2_engine_api, an INTERFACE target choosing
# between the two by the linking target's NIFF2_WHITE_BOX property (set at the end of this file).
set(_niff2_sources ${NIFF2_ENGINE_SOURCES})
if(NIFF2_SHARED)
  add_library(niff2_engine OBJECT ${_niff2_sources})
  add_library(niff2_engine_shared SHARED $<TARGET_OBJECTS:niff2_engine>)
  add_library(niff2_engine_internal STATIC $<TARGET_OBJECTS:niff2_engine>)
  set_target_properties(niff2_engine_shared PROPERTIES
    EXPORT_NAME engine OUTPUT_NAME niff2_engine
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  add_library(niff2_engine_api INTERFACE)
  target_link_libraries(niff2_engine_api INTERFACE
    "$<IF:$<BOOL:$<TARGET_PROPERTY:NIFF2_WHITE_BOX>>,niff2_engine_internal,niff2_engine_shared>")
  add_library(niff2::engine ALIAS niff2_engine_api)
  set(_niff2_linked niff2_engine niff2_engine_shared niff2_engine_internal)
  set(_niff2_installed niff2_engine_shared)
else()
  add_library(niff2_engine STATIC ${_niff2_sources})
  add_library(niff2::engine ALIAS niff2_engine)
  set_target_properties(niff2_engine PROPERTIES EXPORT_NAME engine)
  set(_niff2_linked niff2_engine)
  set(_niff2_installed niff2_engine)
endif()

# The public interface: include/ and the generated include/niff2/export.hpp (NIFF2_API), C++20.
# Nothing else: no xsimd, no -m flag, no warning flag reaches a consumer.
foreach(t IN LISTS _niff2_linked)
  target_compile_features(${t} PUBLIC cxx_std_20)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # TBB is private: a static library carries it as $<LINK_ONLY:TBB::tbb> (niff2Config.cmake
  # finds it again); xsimd is header-only and stays $<BUILD_INTERFACE:...> (toolchain.md §2.1).
  target_link_libraries(${t} PRIVATE TBB::tbb PkgConfig::XXHASH)
endforeach()
set_target_properties(niff2_engine PROPERTIES
  POSITION_INDEPENDENT_CODE ON          # a static niff2 can go into a host's .so plugin
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  DEFINE_SYMBOL NIFF2_ENGINE_EXPORTS)
target_compile_definitions(niff2_engine PRIVATE NIFF2_ENGINE_EXPORTS)
if(NIFF2_HAVE_XXH3_DISPATCH)
  target_compile_definitions(niff2_engine PRIVATE NIFF2_XXH3_DISPATCH)  # compile/clip_file.cpp
endif()
generate_export_header(niff2_engine BASE_NAME niff2 EXPORT_MACRO_NAME NIFF2_API
  EXPORT_FILE_NAME ${CMAKE_CURRENT_BINARY_DIR}/include/niff2/export.hpp)
target_include_directories(niff2_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/engine)
target_link_libraries(niff2_engine PRIVATE $<BUILD_INTERFACE:xsimd>
                                                 $<BUILD_INTERFACE:niff2_warnings>)
# One floating-point contraction policy everywhere: no fused multiply-add, so that every ISA
# path (and the compiler's own choices) round identically.
target_compile_options(niff2_engine PRIVATE -ffp-contract=off)
# One object library per implementation folder (engine/simd/<isa>/): that folder's flags and the
# engine's private settings; its objects go into the engine library after the baseline TUs (a
# shared build: into both libraries made of niff2_engine's objects).
set(NIFF2_SIMD_OBJECT_LIBRARIES "")
foreach(isa IN LISTS NIFF2_SIMD_IMPLEMENTATIONS)
  set(lib niff2_simd_${isa})
  list(APPEND NIFF2_SIMD_OBJECT_LIBRARIES ${lib})
  add_library(${lib} OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/engine/simd/${isa}/implementation.cpp)
  target_compile_options(${lib} PRIVATE ${NIFF2_SIMD_FLAGS_${isa}})
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_features(${lib} PRIVATE cxx_std_20)
  target_compile_definitions(${lib} PRIVATE NIFF2_ENGINE_EXPORTS)
  target_include_directories(${lib} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
    ${CMAKE_CURRENT_BINARY_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/engine)
  target_compile_options(${lib} PRIVATE -ffp-contract=off)
  target_link_libraries(${lib} PRIVATE $<BUILD_INTERFACE:xsimd> $<BUILD_INTERFACE:niff2_warnings>)
  if(NIFF2_SHARED)
    target_sources(niff2_engine_shared PRIVATE $<TARGET_OBJECTS:${lib}>)
    target_sources(niff2_engine_internal PRIVATE $<TARGET_OBJECTS:${lib}>)
  else()
    target_sources(niff2_engine PRIVATE $<TARGET_OBJECTS:${lib}>)
  endif()
endforeach()
# Fuzz tree: the playback and kernel loops compare counters and floats, never input-shaped
# values, yet comparison tracing there took half of fuzz_fast_vs_reference's time (perf).
# Edge coverage stays; comparison tracing stays everywhere else (reader, Scene, compile).
if(NIFF2_BUILD_FUZZ)
  foreach(src ${_niff2_sources})
    if(src MATCHES "/engine/(crowd|kernels|simd)/")
      set_property(SOURCE ${src} APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)
    endif()
  endforeach()
  foreach(lib IN LISTS NIFF2_SIMD_OBJECT_LIBRARIES)
    target_compile_options(${lib} PRIVATE -fno-sanitize-coverage=trace-cmp)
  endforeach()
endif()

# --- offline code, apart from the runtime ------------------------------------------------------
# niff2::import (import/): glTF → NIFF, an optional installed library on top of niff2::engine.
if(NIFF2_IMPORT)
  add_subdirectory(import)
endif()
# niff2_content (content/): what the CLI ships (the bundled biped, the generated sample) and the
# model builder behind them; linked by the CLI, tests, fuzz targets and benchmarks, never
# installed. niff2_testlib (testlib/): test-only helpers (tolerances, the sample folder, rigs).
# Neither is built for a project that embeds niff2: it gets niff2::engine alone.
if(NIFF2_BUILD_TESTS OR NIFF2_BUILD_TOOLS OR NIFF2_BUILD_BENCH OR NIFF2_BUILD_FUZZ)
  add_subdirectory(content)
endif()
if(NIFF2_BUILD_TESTS OR NIFF2_BUILD_BENCH OR NIFF2_BUILD_FUZZ)
  add_subdirectory(testlib)
endif()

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

# --- shared builds: which in-tree targets are white-box -------------------------------------
# A target with engine/ on its include path may call engine internals, which the .so hides: it
# links niff2_engine_internal (the same objects, as a static archive). Everything else (the CLI,
# niff2_gen_corpus, consumers) links the .so, so a public declaration without NIFF2_API fails to
# link there (docs/packaging.md).
if(NIFF2_SHARED)
  foreach(dir tests bench fuzz tools/niff2)
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
      continue()
    endif()
    get_property(_added DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} PROPERTY SUBDIRECTORIES)
    if(NOT "${CMAKE_CURRENT_SOURCE_DIR}/${dir}" IN_LIST _added)
      continue()
    endif()
    get_property(_targets DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t IN LISTS _targets)
      get_target_property(_dirs ${t} INCLUDE_DIRECTORIES)
      if(_dirs AND "${CMAKE_CURRENT_SOURCE_DIR}/engine" IN_LIST _dirs)
        set_property(TARGET ${t} PROPERTY NIFF2_WHITE_BOX ON)
      endif()
    endforeach()
  endforeach()
endif()

# --- install: headers, the library, the CMake package (docs/packaging.md) --------------------
if(NIFF2_INSTALL)
  include(CMakePackageConfigHelpers)
  set(NIFF2_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/niff2)
  if(TARGET niff2_import)  # niff2::import in the same package, when it is built
    list(APPEND _niff2_installed niff2_import)
  endif()
  install(TARGETS ${_niff2_installed} EXPORT niff2Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # Every public header; gltf_import.hpp only with the library that implements it.
  set(_niff2_header_filter PATTERN "*.hpp")
  if(NOT TARGET niff2_import)
    list(APPEND _niff2_header_filter PATTERN "gltf_import.hpp" EXCLUDE)
  endif()
  install(DIRECTORY include/niff2 DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING ${_niff2_header_filter})
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/niff2/export.hpp
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/niff2)
  install(EXPORT niff2Targets NAMESPACE niff2:: DESTINATION ${NIFF2_CMAKE_DIR})
  configure_package_config_file(cmake/niff2Config.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/niff2Config.cmake INSTALL_DESTINATION ${NIFF2_CMAKE_DIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/niff2ConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/niff2Config.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/niff2ConfigVersion.cmake
          DESTINATION ${NIFF2_CMAKE_DIR})
  if(TARGET niff2)  # the command-line tool
    set_target_properties(niff2 PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
    install(TARGETS niff2 RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    # The bundled character, where an installed `niff2 demo` / `niff2 bench` look for it.
    install(FILES data/biped.niff DESTINATION ${CMAKE_INSTALL_DATADIR}/niff2)
  endif()
endif()
