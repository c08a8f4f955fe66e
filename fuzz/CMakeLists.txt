# Each fuzz/fuzz_<name>.cpp defines LLVMFuzzerTestOneInput. Every tree builds a replay
# executable per target that runs fuzz/corpus/<name>/* as a ctest; the clang 'fuzz' preset also
# builds the libFuzzer executable.
# fuzz_import_gltf and the seed generator (which writes glTF seeds too) need niff2::import.
file(GLOB NIFF2_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(_import_library "")
if(TARGET niff2_import)
  set(_import_library niff2::import)
else()
  list(FILTER NIFF2_FUZZ_TARGETS EXCLUDE REGEX "/fuzz_import_gltf\\.cpp$")
endif()
foreach(src ${NIFF2_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" short ${name})
  add_executable(${name}_replay ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
  target_link_libraries(${name}_replay PRIVATE niff2::engine ${_import_library} niff2_testlib
                                               niff2_warnings)
  target_include_directories(${name}_replay PRIVATE ${PROJECT_SOURCE_DIR}/engine)
  if(name STREQUAL "fuzz_load_compiled")  # reseals inputs' checksums (XXH3-64)
    target_link_libraries(${name}_replay PRIVATE PkgConfig::XXHASH)
  endif()
  if(name STREQUAL "fuzz_import_gltf")
    # Check 4: the importer's loader (import/gltf_source.hpp) and the tests' glTF evaluator.
    set(_import_check_dirs ${PROJECT_SOURCE_DIR}/import ${PROJECT_SOURCE_DIR}/tests/import)
    target_include_directories(${name}_replay PRIVATE ${_import_check_dirs})
  endif()
  if(NIFF2_BUILD_TESTS)
    add_test(NAME ${name}_corpus
             COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${short})
    if(name MATCHES "_vs_reference$")
      # The differentials must compare most of what they are given (issue 14's 80 %): of the
      # inputs, and of their node-frames (fast_vs_reference_check.hpp, print_tally).
      set_tests_properties(${name}_corpus PROPERTIES ENVIRONMENT "NIFF2_FUZZ_MIN_COMPARED=80")
    elseif(name STREQUAL "fuzz_crowd_api")
      # Of the inputs, blend node-steps and palette node-frames (crowd_api_check.hpp,
      # print_api_tally), and some LOD step with inactive nodes and one skipped by an interval.
      set_tests_properties(${name}_corpus PROPERTIES ENVIRONMENT "NIFF2_FUZZ_MIN_COMPARED=80")
    endif()
  endif()
  if(NIFF2_BUILD_FUZZ)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE niff2::engine ${_import_library} niff2_testlib)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/engine)
    if(name STREQUAL "fuzz_load_compiled")
      target_link_libraries(${name} PRIVATE PkgConfig::XXHASH)
    endif()
    if(name STREQUAL "fuzz_import_gltf")
      target_include_directories(${name} PRIVATE ${_import_check_dirs})
    endif()
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

# Seed corpus generator (no gtest): niff2_gen_corpus <out_dir> [count] [first_seed] writes the
# generated files of testlib/generate.hpp and malformed variants; --gltf <out_dir> the glTF seeds.
# See fuzz/README.md.
if(TARGET niff2_import)
  add_executable(niff2_gen_corpus ${CMAKE_CURRENT_SOURCE_DIR}/gen_corpus.cpp)
  target_link_libraries(niff2_gen_corpus PRIVATE niff2::engine niff2_testlib niff2_warnings)
  # --gltf: the glTF seeds come from the tests' glTF writer (header-only, nlohmann-json).
  target_include_directories(niff2_gen_corpus PRIVATE ${PROJECT_SOURCE_DIR}/tests/import)
endif()
