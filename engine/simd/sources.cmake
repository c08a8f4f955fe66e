# engine/simd: one implementation per ISA (docs/isa-dispatch.md). The ISA choice and the list of
# implementations are baseline TUs of niff2_engine; each implementation is the one TU of its
# folder, engine/simd/<isa>/implementation.cpp, compiled as an object library of its own with
# the flags of that folder (NIFF2_SIMD_FLAGS_<isa>; the top-level CMakeLists.txt builds them).
set(_niff2_simd_dir ${CMAKE_CURRENT_LIST_DIR})
list(APPEND NIFF2_ENGINE_SOURCES ${_niff2_simd_dir}/isa.cpp ${_niff2_simd_dir}/implementation.cpp)
# Plainest first: the objects are linked in this order, so a leak, if one ever slipped past the
# ODR rule, would resolve to baseline code.
set(NIFF2_SIMD_IMPLEMENTATIONS scalar)
set(NIFF2_SIMD_FLAGS_scalar "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  list(APPEND NIFF2_SIMD_IMPLEMENTATIONS sse2 avx2 avx512)
  set(NIFF2_SIMD_FLAGS_sse2 "")  # part of x86-64
  set(NIFF2_SIMD_FLAGS_avx2 -mavx2 -mfma)
  # xsimd 8.1's avx512f float code uses DQ instructions (toolchain notes §2.1.3).
  set(NIFF2_SIMD_FLAGS_avx512 -mavx512f -mavx512dq -mavx2 -mfma)
  set_source_files_properties(${_niff2_simd_dir}/isa.cpp ${_niff2_simd_dir}/implementation.cpp
    PROPERTIES COMPILE_DEFINITIONS NIFF2_SIMD_X86=1)
endif()
unset(_niff2_simd_dir)
