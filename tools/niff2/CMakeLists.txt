find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
file(GLOB NIFF2_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(niff2 ${NIFF2_CLI_SOURCES})
target_link_libraries(niff2 PRIVATE niff2::engine niff2_testlib CLI11::CLI11
                                    nlohmann_json::nlohmann_json niff2_warnings)
