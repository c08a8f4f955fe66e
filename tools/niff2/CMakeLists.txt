find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# SVG pictures of the tool (`plot`, `bench --plot`): curves sampled with the reference rules
# (engine/reference/rules.hpp). A library of its own so that tests/tools/plot_svg_test.cpp can read
# the SVG it writes; not installed.
add_library(niff2_plot STATIC ${CMAKE_CURRENT_SOURCE_DIR}/plot.cpp ${CMAKE_CURRENT_SOURCE_DIR}/svg.cpp)
target_include_directories(niff2_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                      PRIVATE ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(niff2_plot PUBLIC niff2::engine PRIVATE niff2_warnings)
target_compile_options(niff2_plot PRIVATE -ffp-contract=off)  # as when it was part of the engine

file(GLOB NIFF2_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM NIFF2_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/plot.cpp
                                   ${CMAKE_CURRENT_SOURCE_DIR}/svg.cpp)
add_executable(niff2 ${NIFF2_CLI_SOURCES})
target_link_libraries(niff2 PRIVATE niff2::engine niff2::import niff2_content niff2_plot
                                    CLI11::CLI11 nlohmann_json::nlohmann_json niff2_warnings)
# niff2 demo: stb_image_write (Debian libstb-dev, header-only) and the bundled biped's path.
find_path(NIFF2_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)
target_include_directories(niff2 SYSTEM PRIVATE ${NIFF2_STB_INCLUDE_DIR})
target_compile_definitions(niff2 PRIVATE NIFF2_BIPED_NIFF="${PROJECT_SOURCE_DIR}/data/biped.niff"
                                    NIFF2_VERSION="${PROJECT_VERSION}")
