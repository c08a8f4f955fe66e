// The one way this project includes tiny_gltf.h (Debian libtinygltf-dev 2.7.0, header-only use):
// the same configuration macros in every TU that includes it, so the TinyGLTF class is the same
// everywhere. tinygltf_impl.cpp defines TINYGLTF_IMPLEMENTATION before including this.
//
// No image support: the importer reads node hierarchies and animations only, so images are
// neither decoded (no stb_image, hence no libstb-dev) nor read from disk; gltf_load.cpp installs
// an image callback that accepts and ignores embedded image bytes. JSON is nlohmann-json3-dev.
#pragma once

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE

#include <tiny_gltf.h>
