# Reference rules (SEMANTICS.md §1, §2, §4.2, §6).
list(APPEND NIFF2_ENGINE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/rules.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rules_sampling.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rules_rotation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rules_aim.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rules_ik.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rules_blend.cpp)
list(APPEND NIFF2_ENGINE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/evaluate.cpp)  # Scene evaluation driver
