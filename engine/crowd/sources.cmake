# engine/crowd: block playback, Evaluator, Crowd (TBB). The crowd kernel bodies (crowd_bodies.hpp,
# special_nodes.hpp, palette_bodies.hpp) are instantiated once per ISA by engine/simd/.
set(_niff2_crowd_dir ${CMAKE_CURRENT_LIST_DIR})
list(APPEND NIFF2_ENGINE_SOURCES
  ${_niff2_crowd_dir}/crowd_kernels.cpp
  ${_niff2_crowd_dir}/playback.cpp
  ${_niff2_crowd_dir}/palette.cpp
  ${_niff2_crowd_dir}/evaluator.cpp
  ${_niff2_crowd_dir}/lod.cpp
  ${_niff2_crowd_dir}/crowd.cpp)
unset(_niff2_crowd_dir)
