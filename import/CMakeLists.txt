# niff2::import: glTF 2.0 → NIFF 2.0 (include/niff2/gltf_import.hpp, docs/gltf-import.md).
# Offline code on top of niff2::engine, which knows nothing of it.
#
# tinygltf (Debian libtinygltf-dev) is used header-only: tinygltf_impl.cpp compiles its
# implementation, without image support, so only tiny_gltf.h and nlohmann/json.hpp
# (nlohmann-json3-dev) are needed, at build time only: nothing of them reaches the installed
# library's interface. Both are added as system include directories of the TUs that include
# tiny_gltf.h, so their own warnings stay out of ours.
find_path(NIFF2_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_path(NIFF2_NLOHMANN_JSON_INCLUDE_DIR nlohmann/json.hpp REQUIRED)
set(_tinygltf_tus ${CMAKE_CURRENT_SOURCE_DIR}/tinygltf_impl.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/gltf_load.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/gltf_accessors.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/gltf_nodes.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/gltf_animation.cpp)
set(_tinygltf_flags "")
foreach(dir IN LISTS NIFF2_TINYGLTF_INCLUDE_DIR NIFF2_NLOHMANN_JSON_INCLUDE_DIR)
  # Never -isystem a compiler's own include directory (it breaks #include_next in libstdc++).
  if(NOT dir IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES AND NOT dir IN_LIST _tinygltf_flags)
    list(APPEND _tinygltf_flags -isystem ${dir})
  endif()
endforeach()
if(_tinygltf_flags)
  set_source_files_properties(${_tinygltf_tus} PROPERTIES COMPILE_OPTIONS "${_tinygltf_flags}")
endif()

# Static in every build (PIC, hidden visibility like the engine, so it can go into a host's .so).
# With NIFF2_SHARED it links libniff2_engine.so, whose reference rules it samples with
# (engine/reference/rules.hpp, the declarations marked NIFF2_API for this library and the tool).
add_library(niff2_import STATIC
  ${_tinygltf_tus}
  ${CMAKE_CURRENT_SOURCE_DIR}/gltf_curves.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/gltf_resample.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/gltf_import.cpp)
add_library(niff2::import ALIAS niff2_import)
set_target_properties(niff2_import PROPERTIES
  EXPORT_NAME import
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# "import/gltf_*.hpp" from the project root, "reference/rules.hpp" from engine/.
target_include_directories(niff2_import PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine)
# niff2::engine brings include/ and C++20. In the build tree it is whichever form the linking
# target needs (see the white-box note in the top-level CMakeLists.txt); installed, the target
# the package exports as niff2::engine (the .a or the .so).
if(NIFF2_SHARED)
  set(_engine_exported niff2_engine_shared)
else()
  set(_engine_exported niff2_engine)
endif()
target_link_libraries(niff2_import
  PUBLIC $<BUILD_INTERFACE:niff2::engine> $<INSTALL_INTERFACE:${_engine_exported}>
  PRIVATE $<BUILD_INTERFACE:niff2_warnings>)
target_compile_options(niff2_import PRIVATE -ffp-contract=off)
