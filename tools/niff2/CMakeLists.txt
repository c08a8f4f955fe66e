find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
file(GLOB NIFF2_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(niff2 ${NIFF2_CLI_SOURCES})
target_link_libraries(niff2 PRIVATE niff2::engine niff2_testlib CLI11::CLI11
                                    nlohmann_json::nlohmann_json niff2_warnings)
# niff2 demo: stb_image_write (Debian libstb-dev, header-only) and the bundled biped's path.
find_path(NIFF2_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)
target_include_directories(niff2 SYSTEM PRIVATE ${NIFF2_STB_INCLUDE_DIR})
target_compile_definitions(niff2 PRIVATE NIFF2_BIPED_NIFF="${PROJECT_SOURCE_DIR}/data/biped.niff"
                                    NIFF2_VERSION="${PROJECT_VERSION}")
