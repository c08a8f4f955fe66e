find_package(benchmark 1.7 REQUIRED)
file(GLOB NIFF2_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(niff2_bench ${NIFF2_BENCH_SOURCES})
target_link_libraries(niff2_bench PRIVATE niff2::engine niff2_content niff2_testlib benchmark::benchmark
                                          niff2_warnings)
target_include_directories(niff2_bench PRIVATE ${PROJECT_SOURCE_DIR}/engine)
get_filename_component(NIFF2_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(niff2_bench PRIVATE NIFF2_SHARED_DIR="${NIFF2_SHARED_DIR}")

# Deep and wide graphs (bench_graph.cpp): no stage's CPU time per node may grow more than 4
# times from 10,000 to 100,000 nodes, or niff2_bench exits 1 (what a quadratic step does; a
# ratio of CPU times, so a busy machine cannot fail it). glibc's malloc would otherwise map
# the 34 MB result of a 100,000-node reference::evaluate afresh on every call and return it on
# free, and the page faults of that cost 5 times the evaluation itself: a step of the
# allocator, not of the algorithm, which the two settings below keep out of the measurement.
if(NIFF2_BUILD_TESTS)
  add_test(NAME niff2_graph_budget
           COMMAND niff2_bench --benchmark_filter=^graph_ --benchmark_format=console)
  set_tests_properties(niff2_graph_budget PROPERTIES TIMEOUT 900 ENVIRONMENT
                       "MALLOC_MMAP_THRESHOLD_=2000000000;MALLOC_TRIM_THRESHOLD_=2000000000")
endif()
