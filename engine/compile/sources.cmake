# engine/compile: Scene → CompiledClip (segment records, slots, sections, schedule).
list(APPEND NIFF2_ENGINE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/compile.cpp)
