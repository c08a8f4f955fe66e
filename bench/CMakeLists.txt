find_package(benchmark 1.7 REQUIRED)
file(GLOB NIFF2_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(niff2_bench ${NIFF2_BENCH_SOURCES})
target_link_libraries(niff2_bench PRIVATE niff2::engine niff2_content niff2_testlib benchmark::benchmark
                                          niff2_warnings)
target_include_directories(niff2_bench PRIVATE ${PROJECT_SOURCE_DIR}/engine)
get_filename_component(NIFF2_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(niff2_bench PRIVATE NIFF2_SHARED_DIR="${NIFF2_SHARED_DIR}")

# Deep and wide graphs (bench_graph.cpp): every stage within its time budget, or niff2_bench
# exits 1. A benchmark with a budget, not a timed unit test (issue 6).
if(NIFF2_BUILD_TESTS)
  add_test(NAME niff2_graph_budget
           COMMAND niff2_bench --benchmark_filter=^graph_ --benchmark_format=console)
  set_tests_properties(niff2_graph_budget PROPERTIES TIMEOUT 900)
endif()
