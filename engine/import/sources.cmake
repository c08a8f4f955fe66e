# Data in and out of NIFF other than NIFF bytes: glTF import (gltf_*.cpp, docs/gltf-import.md)
# and SVG curve plots of a channel (plot.cpp, svg.cpp), both used by the niff2 tool.
#
# tinygltf (Debian libtinygltf-dev) is used header-only: tinygltf_impl.cpp compiles its
# implementation, without image support, so only tiny_gltf.h and nlohmann/json.hpp
# (nlohmann-json3-dev) are needed. Both are looked up here and added as system include
# directories of the two TUs that include tiny_gltf.h, so its own warnings stay out of ours.
find_path(NIFF2_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_path(NIFF2_NLOHMANN_JSON_INCLUDE_DIR nlohmann/json.hpp REQUIRED)
set(NIFF2_TINYGLTF_TUS ${CMAKE_CURRENT_LIST_DIR}/tinygltf_impl.cpp
                       ${CMAKE_CURRENT_LIST_DIR}/gltf_load.cpp)
set(NIFF2_TINYGLTF_FLAGS "")
foreach(dir IN LISTS NIFF2_TINYGLTF_INCLUDE_DIR NIFF2_NLOHMANN_JSON_INCLUDE_DIR)
  # Never -isystem a compiler's own include directory (it breaks #include_next in libstdc++).
  if(NOT dir IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES AND NOT dir IN_LIST NIFF2_TINYGLTF_FLAGS)
    list(APPEND NIFF2_TINYGLTF_FLAGS -isystem ${dir})
  endif()
endforeach()
if(NIFF2_TINYGLTF_FLAGS)
  set_source_files_properties(${NIFF2_TINYGLTF_TUS} PROPERTIES COMPILE_OPTIONS "${NIFF2_TINYGLTF_FLAGS}")
endif()
list(APPEND NIFF2_ENGINE_SOURCES
  ${NIFF2_TINYGLTF_TUS}
  ${CMAKE_CURRENT_LIST_DIR}/gltf_curves.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gltf_resample.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gltf_import.cpp
  ${CMAKE_CURRENT_LIST_DIR}/svg.cpp
  ${CMAKE_CURRENT_LIST_DIR}/plot.cpp)
