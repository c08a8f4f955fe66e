# engine/kernels: SIMD kernels behind a run-time dispatched function table (docs/isa-dispatch.md).
# Baseline TUs go to NIFF2_ENGINE_SOURCES; per-ISA TUs to NIFF2_ENGINE_ISA_SOURCES, where the
# top-level CMakeLists.txt adds -m flags by file name (_avx2.cpp, _avx512.cpp).
set(_niff2_kernels_dir ${CMAKE_CURRENT_LIST_DIR})
list(APPEND NIFF2_ENGINE_SOURCES
  ${_niff2_kernels_dir}/isa.cpp
  ${_niff2_kernels_dir}/kernels.cpp
  ${_niff2_kernels_dir}/kernels_scalar.cpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  # Order matters for nothing by design (no symbol is shared between these TUs), but keep the
  # baseline one first anyway so a leak, if one ever slips in, resolves to baseline code.
  list(APPEND NIFF2_ENGINE_ISA_SOURCES
    ${_niff2_kernels_dir}/kernels_sse2.cpp
    ${_niff2_kernels_dir}/kernels_avx2.cpp
    ${_niff2_kernels_dir}/kernels_avx512.cpp)
  set_source_files_properties(${_niff2_kernels_dir}/isa.cpp ${_niff2_kernels_dir}/kernels.cpp
    PROPERTIES COMPILE_DEFINITIONS NIFF2_KERNELS_X86=1)
endif()
unset(_niff2_kernels_dir)
