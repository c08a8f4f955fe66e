# engine/kernels: the rotation kernel bodies (kernel_bodies.hpp, instantiated once per ISA by
# engine/simd/) and the scalar helpers they share with the compiler (kernels.cpp).
list(APPEND NIFF2_ENGINE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/kernels.cpp)
