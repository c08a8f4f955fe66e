// The tinygltf implementation: the only TU that defines TINYGLTF_IMPLEMENTATION.
#define TINYGLTF_IMPLEMENTATION
#include "import/tinygltf_config.hpp"
