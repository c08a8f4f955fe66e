# niff2_content: the content the niff2 tool ships (the bundled walking biped, the generated
# sample of `make-sample`) and the model builder they are made with. Tests, fuzz targets and
# benchmarks build their inputs with it too. Not part of niff2::engine and never installed.
file(GLOB NIFF2_CONTENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(niff2_content STATIC ${NIFF2_CONTENT_SOURCES})
target_include_directories(niff2_content PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(niff2_content PUBLIC niff2::engine PRIVATE niff2_warnings)
