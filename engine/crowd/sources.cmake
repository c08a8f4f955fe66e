# engine/crowd: block playback, Evaluator, Crowd (TBB), and the crowd's own per-ISA kernels.
# Baseline TUs go to NIFF2_ENGINE_SOURCES; per-ISA TUs to NIFF2_ENGINE_ISA_SOURCES (the top-level
# CMakeLists.txt adds -m flags by file name).
set(_niff2_crowd_dir ${CMAKE_CURRENT_LIST_DIR})
list(APPEND NIFF2_ENGINE_SOURCES
  ${_niff2_crowd_dir}/crowd_kernels.cpp
  ${_niff2_crowd_dir}/crowd_scalar.cpp
  ${_niff2_crowd_dir}/playback.cpp
  ${_niff2_crowd_dir}/evaluator.cpp
  ${_niff2_crowd_dir}/crowd.cpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  list(APPEND NIFF2_ENGINE_ISA_SOURCES
    ${_niff2_crowd_dir}/crowd_sse2.cpp
    ${_niff2_crowd_dir}/crowd_avx2.cpp
    ${_niff2_crowd_dir}/crowd_avx512.cpp)
  set_source_files_properties(${_niff2_crowd_dir}/crowd_kernels.cpp
    PROPERTIES COMPILE_DEFINITIONS NIFF2_KERNELS_X86=1)
endif()
unset(_niff2_crowd_dir)
