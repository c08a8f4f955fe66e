find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

# One test binary; every tests/<folder>/*.cpp is a part of it, one folder per source folder
# (engine/<folder>, import/, tools/, content/, testlib/, fuzz/); in format/, scene/ and compile/
# one <unit>_test.cpp per source unit (docs/architecture.md). The importer's and the tool's
# pictures' tests only when those are built (NIFF2_IMPORT, NIFF2_BUILD_TOOLS).
set(_test_folders format scene reference compile crowd kernels simd import tools content testlib
                  fuzz)
set(NIFF2_TEST_SOURCES "")
set(_test_include_dirs "")
foreach(folder IN LISTS _test_folders)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  list(APPEND NIFF2_TEST_SOURCES ${_sources})
  list(APPEND _test_include_dirs ${CMAKE_CURRENT_SOURCE_DIR}/${folder})  # its test helpers
endforeach()
set(_optional_libraries "")
if(TARGET niff2_import)
  list(APPEND _optional_libraries niff2::import)
else()
  list(FILTER NIFF2_TEST_SOURCES EXCLUDE REGEX "/import_gltf_[^/]*\\.cpp$")
endif()
if(TARGET niff2_plot)
  list(APPEND _optional_libraries niff2_plot)
else()
  list(FILTER NIFF2_TEST_SOURCES EXCLUDE REGEX "/plot_svg_test\\.cpp$")
endif()
add_executable(niff2_tests ${NIFF2_TEST_SOURCES})
target_link_libraries(niff2_tests PRIVATE niff2::engine ${_optional_libraries} niff2_content
                                          niff2_testlib GTest::gtest_main niff2_warnings
                                          PkgConfig::XXHASH)  # clip_file_test.cpp: XXH3
# engine/ for white-box tests of engine internals, the root for import/'s internal headers.
# Each test folder for the helpers its tests share (engine_test_util.hpp, ...).
target_include_directories(niff2_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine ${PROJECT_SOURCE_DIR}
                                               ${_test_include_dirs})
# Real sample files live outside the project (never copied in); tests skip when absent.
get_filename_component(NIFF2_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(niff2_tests PRIVATE NIFF2_SHARED_DIR="${NIFF2_SHARED_DIR}")
# The bundled biped of this checkout, by absolute path (__FILE__ may be relative, e.g. under ccache).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/content/biped_test.cpp PROPERTIES
                            COMPILE_DEFINITIONS NIFF2_BIPED_NIFF="${PROJECT_SOURCE_DIR}/data/biped.niff")
gtest_discover_tests(niff2_tests DISCOVERY_MODE PRE_TEST NO_PRETTY_VALUES
                     PROPERTIES ENVIRONMENT "NIFF2_SHARED_DIR=${NIFF2_SHARED_DIR}")
# Skipped (with what does not run) when ../shared is absent; a failure with
# NIFF2_REQUIRE_SAMPLES=1 (.ci/run). The real-file tests themselves skip or fail the same way.
add_test(NAME niff2_shared_samples
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/require_present.sh NIFF2_REQUIRE_SAMPLES
                 "../shared/samples (real files)"
                 ${NIFF2_SHARED_DIR}/samples/OyajiGirl.niff ${NIFF2_SHARED_DIR}/samples/walk.nif
                 ${NIFF2_SHARED_DIR}/samples/kirikobu.niff)
set_tests_properties(niff2_shared_samples PROPERTIES SKIP_RETURN_CODE 77)

# The whole suite again on lower CPUs, so the SSE2 and AVX2 paths run on this AVX-512 host,
# but for the quantised key-record variants (RecordForm::kQuantisedKeys): their compile runs
# the reference evaluator at every key frame, a third of the suite's time under emulation, and
# their kernels are the key records' with a scalar decode, which every ISA runs natively when
# the tests force it (engine_test::isas()).
find_program(NIFF2_QEMU_X86_64 qemu-x86_64)
if(NOT NIFF2_SANITIZE AND NOT NIFF2_SANITIZE_THREAD AND NOT NIFF2_BUILD_FUZZ
   AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  if(NIFF2_QEMU_X86_64)
    foreach(cpu Nehalem Haswell)
      add_test(NAME niff2_tests_qemu_${cpu}
               COMMAND ${NIFF2_QEMU_X86_64} -cpu ${cpu} $<TARGET_FILE:niff2_tests>
                       "--gtest_filter=-*_quantised:*Quantised*")
      set_tests_properties(niff2_tests_qemu_${cpu} PROPERTIES
                           ENVIRONMENT "NIFF2_SHARED_DIR=${NIFF2_SHARED_DIR}" TIMEOUT 1800)
    endforeach()
  else()
    # Without qemu the lower-CPU runs would vanish from the list: a skip that says so instead,
    # and a failure with NIFF2_REQUIRE_QEMU=1 (.ci/run, which installs qemu-user).
    add_test(NAME niff2_tests_qemu_missing
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/require_present.sh NIFF2_REQUIRE_QEMU
                     "qemu-x86_64 (the SSE2 and AVX2 runs niff2_tests_qemu_Nehalem, _Haswell)")
    set_tests_properties(niff2_tests_qemu_missing PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endif()

# The command line, end to end (exit codes and output forms of shared/spec/CLI.md).
if(TARGET niff2)
  add_test(NAME niff2_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli/cli_test.sh
                                  $<TARGET_FILE:niff2> ${NIFF2_SHARED_DIR})
endif()

# No AVX code may leak out of a per-ISA translation unit into shared weak symbols (ODR,
# docs/isa-dispatch.md): a leak turns into SIGILL on older CPUs.
set(_isa_objects "")
foreach(lib IN LISTS NIFF2_SIMD_OBJECT_LIBRARIES)
  list(APPEND _isa_objects $<TARGET_OBJECTS:${lib}>)
endforeach()
add_test(NAME niff2_isa_symbols
         COMMAND sh ${PROJECT_SOURCE_DIR}/engine/simd/check_isa_symbols.sh ${_isa_objects}
         COMMAND_EXPAND_LISTS)

# No fused multiply-add in the engine's machine code (docs/isa-dispatch.md): one would round
# differently on one ISA.
add_test(NAME niff2_no_fma
         COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/check-no-fma.sh $<TARGET_OBJECTS:niff2_engine>
                 ${_isa_objects}
         COMMAND_EXPAND_LISTS)

# Every output of the command unchanged (scripts/output-digests.sh; issue 12's restructuring
# check): digests of sample (fast on every ISA, reference), validate --json and roundtrip.
if(TARGET niff2 AND NOT NIFF2_SANITIZE AND NOT NIFF2_SANITIZE_THREAD  # niff2_gen_corpus: fuzz/
   AND NOT NIFF2_SANITIZE_UNDEFINED)
  add_test(NAME niff2_output_digests
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/output-digests.sh check
                   $<TARGET_FILE:niff2> $<TARGET_FILE:niff2_gen_corpus>)
  set_tests_properties(niff2_output_digests PROPERTIES
                       ENVIRONMENT "NIFF2_SHARED_DIR=${NIFF2_SHARED_DIR}" TIMEOUT 1800)
endif()
