// The crowd picture as a PNG file (stb_image_write encodes it in memory; the file is written
// here, every write and the close checked, so a full disk is an error and not a silent success).
#pragma once

#include <string>

#include "demo_image.hpp"

namespace niff2::demo {

// Writes `canvas` to `path`; false (and `error` says why) when encoding, any write or the
// close fails.
bool write_png(const std::string& path, const Canvas& canvas, std::string& error);

}  // namespace niff2::demo
