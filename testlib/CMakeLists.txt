# niff2_testlib: helpers for tests, fuzz targets and benchmarks only (tolerances, the shared
# sample folder, the crowd rigs). The niff2 tool never links it.
file(GLOB NIFF2_TESTLIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(niff2_testlib STATIC ${NIFF2_TESTLIB_SOURCES})
target_include_directories(niff2_testlib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(niff2_testlib PUBLIC niff2_content niff2::engine PRIVATE niff2_warnings)
get_filename_component(NIFF2_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(niff2_testlib PRIVATE NIFF2_SHARED_DIR="${NIFF2_SHARED_DIR}")
