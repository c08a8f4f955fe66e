# Scene: nodes, parents, constraint targets, IK chains, the dependency schedule (SEMANTICS.md §3–§6).
# scene.cpp runs the phases of scene_building.hpp in order.
list(APPEND NIFF2_ENGINE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/cycle_breaking.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dependencies.cpp
  ${CMAKE_CURRENT_LIST_DIR}/file_graph.cpp
  ${CMAKE_CURRENT_LIST_DIR}/graph.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lod.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene.cpp
  ${CMAKE_CURRENT_LIST_DIR}/targets.cpp)
