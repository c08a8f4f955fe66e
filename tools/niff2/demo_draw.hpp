// The crowd picture of `niff2 demo`: a subset of the instances, each in a cell of a grid, drawn
// as bones (parent → child lines, left and right coloured apart, the far side paler), joints,
// a head outline, helper nodes (constraint and IK targets) and the ground under each figure.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "demo_image.hpp"
#include "niff2/engine.hpp"
#include "niff2/scene.hpp"

namespace niff2::demo {

struct PictureInfo {
  std::size_t drawn = 0;
  int columns = 0, rows = 0;
  int width = 0, height = 0;
};

struct Picture {
  PictureInfo info;
  Canvas canvas;
};

// The instances `subset` of `crowd` (whose world matrices are `worlds`, Crowd::advance's output),
// seen from view angles yaw and pitch in degrees; `title` heads the picture.
Picture draw_crowd(const Scene& scene, const Crowd& crowd, const std::vector<float>& worlds,
                   const std::vector<std::size_t>& subset, ClipRange range, double yaw,
                   double pitch, const std::string& title);

}  // namespace niff2::demo
