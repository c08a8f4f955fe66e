# engine/kernels: the rotation kernel bodies (kernel_bodies.hpp, instantiated once per ISA by
# engine/simd/), the scalar helpers they share with the compiler (kernels.cpp), and the
# huge-page memory of the big float tables (huge_pages.cpp).
list(APPEND NIFF2_ENGINE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/kernels.cpp
                                 ${CMAKE_CURRENT_LIST_DIR}/huge_pages.cpp)
