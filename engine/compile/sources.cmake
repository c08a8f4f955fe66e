# engine/compile: Scene → CompiledClip (segment records, slots, sections, schedule), one file a
# step in pipeline order; compile.cpp runs them.
list(APPEND NIFF2_ENGINE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/local_spec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/segment_conditioning.cpp
  ${CMAKE_CURRENT_LIST_DIR}/record_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/roles.cpp
  ${CMAKE_CURRENT_LIST_DIR}/world_error.cpp
  ${CMAKE_CURRENT_LIST_DIR}/quantise.cpp
  ${CMAKE_CURRENT_LIST_DIR}/slots.cpp
  ${CMAKE_CURRENT_LIST_DIR}/record_groups.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sections.cpp
  ${CMAKE_CURRENT_LIST_DIR}/schedule.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lod_layout.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clip_stats.cpp
  ${CMAKE_CURRENT_LIST_DIR}/compile.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clip_arena.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clip_file.cpp)
