// Drawing for `niff2 demo`: an RGB canvas with anti-aliased lines, discs, rectangles and text,
// and the orthographic camera the crowd picture is seen through. Header-only (the tests include
// it); PNG encoding is stb_image_write's, in cmd_demo.cpp.
//
//   niff2::demo::Canvas c(640, 480, {255, 255, 255});
//   const niff2::demo::Camera cam = niff2::demo::Camera::from_angles(-60, 15);
//   const auto a = cam.project({0, 1, 0}), b = cam.project({0, 0, 0});
//   c.line(100 + 50 * a.x, 200 - 50 * a.y, 100 + 50 * b.x, 200 - 50 * b.y, {0, 0, 0}, 2.0);
//
// Every drawing call clips to the canvas: any coordinates (off-canvas, huge, NaN) are safe and
// never touch memory outside the pixel buffer.
#pragma once

#include <stb/stb_easy_font.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace niff2::demo {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

class Canvas {
 public:
  Canvas(int width, int height, Rgb background)
      : width_(std::max(width, 0)),
        height_(std::max(height, 0)),
        pixels_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3),
        clip_{0, 0, width_, height_} {
    fill_rect(0, 0, width_, height_, background);
  }
  int width() const { return width_; }
  int height() const { return height_; }
  // Rows top to bottom, 3 bytes (R, G, B) a pixel: what stbi_write_png takes.
  const std::vector<std::uint8_t>& pixels() const { return pixels_; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  Rgb at(int x, int y) const {
    if (!inside(x, y)) return {};
    const std::size_t i = index(x, y);
    return {pixels_[i], pixels_[i + 1], pixels_[i + 2]};
  }

  // Drawing calls write only inside [x0, x1) × [y0, y1) ∩ the canvas until clear_clip().
  void set_clip(int x0, int y0, int x1, int y1) {
    clip_ = {std::clamp(x0, 0, width_), std::clamp(y0, 0, height_), std::clamp(x1, 0, width_),
             std::clamp(y1, 0, height_)};
  }
  void clear_clip() { clip_ = {0, 0, width_, height_}; }
  bool writable(int x, int y) const {
    return x >= clip_[0] && y >= clip_[1] && x < clip_[2] && y < clip_[3];
  }

  // Mixes `c` into pixel (x, y) with weight alpha in [0, 1]; outside the clip: nothing.
  void blend(int x, int y, Rgb c, double alpha) {
    if (!writable(x, y) || !(alpha > 0)) return;
    alpha = std::min(alpha, 1.0);
    const std::size_t i = index(x, y);
    const std::array<std::uint8_t, 3> src{c.r, c.g, c.b};
    for (std::size_t k = 0; k < 3; ++k) {
      const double v = pixels_[i + k] + alpha * (src[k] - pixels_[i + k]);
      pixels_[i + k] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }

  // The pixels [x0, x1) × [y0, y1), clipped.
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c) {
    x0 = std::max(x0, clip_[0]);
    y0 = std::max(y0, clip_[1]);
    x1 = std::min(x1, clip_[2]);
    y1 = std::min(y1, clip_[3]);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const std::size_t i = index(x, y);
        pixels_[i] = c.r;
        pixels_[i + 1] = c.g;
        pixels_[i + 2] = c.b;
      }
  }

  // A segment of the given width between two points in pixel coordinates (pixel (x, y) covers
  // [x, x+1) × [y, y+1), its centre is (x + 0.5, y + 0.5)), round caps, anti-aliased by the
  // distance of each pixel centre to the segment. Non-finite coordinates draw nothing.
  void line(double x0, double y0, double x1, double y1, Rgb c, double width = 1.0) {
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1) ||
        !std::isfinite(width) || width <= 0)
      return;
    const double r = width / 2;
    const double pad = r + 1;
    const int bx0 = clamp_x(std::min(x0, x1) - pad), bx1 = clamp_x(std::max(x0, x1) + pad);
    const int by0 = clamp_y(std::min(y0, y1) - pad), by1 = clamp_y(std::max(y0, y1) + pad);
    const double dx = x1 - x0, dy = y1 - y0;
    const double len2 = dx * dx + dy * dy;
    for (int y = by0; y < by1; ++y)
      for (int x = bx0; x < bx1; ++x) {
        const double px = x + 0.5 - x0, py = y + 0.5 - y0;
        const double t = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
        const double ex = px - t * dx, ey = py - t * dy;
        const double dist = std::sqrt(ex * ex + ey * ey);
        blend(x, y, c, std::clamp(r + 0.5 - dist, 0.0, 1.0));
      }
  }

  // A filled disc (anti-aliased edge).
  void disc(double cx, double cy, double radius, Rgb c) { line(cx, cy, cx, cy, c, 2 * radius); }

  // Text in stb_easy_font's bitmap font, top-left at (x, y), each font pixel `scale` pixels
  // wide (the font is about 7 font pixels high). Returns the width drawn, in pixels.
  int text(int x, int y, std::string_view s, Rgb c, int scale = 1) {
    if (s.empty() || scale < 1) return 0;
    std::string buf(s);
    std::vector<char> quads(buf.size() * 300 + 64);  // ~270 bytes a character (stb's estimate)
    const int n = stb_easy_font_print(0, 0, buf.data(), nullptr, quads.data(),
                                      static_cast<int>(quads.size()));
    struct Vertex {
      float x, y, z;
      unsigned char rgba[4];
    };
    static_assert(sizeof(Vertex) == 16);
    for (int q = 0; q < n; ++q) {
      Vertex v[4];
      std::copy_n(quads.data() + static_cast<std::size_t>(q) * sizeof v, sizeof v,
                  reinterpret_cast<char*>(v));
      const float qx0 = std::min({v[0].x, v[1].x, v[2].x, v[3].x});
      const float qx1 = std::max({v[0].x, v[1].x, v[2].x, v[3].x});
      const float qy0 = std::min({v[0].y, v[1].y, v[2].y, v[3].y});
      const float qy1 = std::max({v[0].y, v[1].y, v[2].y, v[3].y});
      fill_rect(x + static_cast<int>(std::lround(qx0 * static_cast<float>(scale))),
                y + static_cast<int>(std::lround(qy0 * static_cast<float>(scale))),
                x + static_cast<int>(std::lround(qx1 * static_cast<float>(scale))),
                y + static_cast<int>(std::lround(qy1 * static_cast<float>(scale))), c);
    }
    return stb_easy_font_width(buf.data()) * scale;
  }

 private:
  std::size_t index(int x, int y) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
            static_cast<std::size_t>(x)) *
           3;
  }
  // Bounding-box limits as loop bounds inside the clip (any double, NaN excluded by callers).
  static int clamp_to(double v, int lo, int hi) {
    return static_cast<int>(
        std::clamp(std::floor(v), static_cast<double>(lo), static_cast<double>(hi)));
  }
  int clamp_x(double v) const { return clamp_to(v, clip_[0], clip_[2]); }
  int clamp_y(double v) const { return clamp_to(v, clip_[1], clip_[3]); }

  int width_, height_;
  std::vector<std::uint8_t> pixels_;
  std::array<int, 4> clip_;  // x0, y0, x1, y1
};

using Vec3 = std::array<double, 3>;

// A point seen by the camera: screen right, screen up (world units), and depth (larger is
// nearer the viewer).
struct Projected {
  double x = 0, y = 0, depth = 0;
};

// An orthographic camera on a sphere around the origin, Y up. yaw 0, pitch 0 looks at the
// figure's front (from +Z toward −Z, world +X to the screen's right); yaw −90 is a side view
// with +Z (the walking direction) to the right; pitch > 0 looks down from above.
struct Camera {
  Vec3 right{1, 0, 0}, up{0, 1, 0}, toward_viewer{0, 0, 1};

  static Camera from_angles(double yaw_degrees, double pitch_degrees) {
    const double kDeg = 3.14159265358979323846 / 180;
    const double yaw = yaw_degrees * kDeg;
    const double pitch = std::clamp(pitch_degrees, -89.0, 89.0) * kDeg;
    Camera c;
    c.toward_viewer = {std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                       std::cos(yaw) * std::cos(pitch)};
    c.right = {std::cos(yaw), 0, -std::sin(yaw)};
    // up = toward_viewer × right
    const Vec3& v = c.toward_viewer;
    const Vec3& r = c.right;
    c.up = {v[1] * r[2] - v[2] * r[1], v[2] * r[0] - v[0] * r[2], v[0] * r[1] - v[1] * r[0]};
    return c;
  }

  Projected project(const Vec3& p) const {
    auto dot = [&p](const Vec3& a) { return a[0] * p[0] + a[1] * p[1] + a[2] * p[2]; };
    return {dot(right), dot(up), dot(toward_viewer)};
  }
};

// The extent of a set of coordinates for framing a picture: [min, max], unless a few outliers
// (a far target, a stray root) stretch it past twice the 5–95 % span; then that span widened by
// 35 % on each side. {0, 0} for an empty set; non-finite values are ignored.
struct Extent {
  double lo = 0, hi = 0;
};
inline Extent robust_extent(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  const auto at = [&v](double q) {
    return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
  };
  const Extent full{v.front(), v.back()};
  const Extent core{at(0.05), at(0.95)};
  const double span = core.hi - core.lo;
  if (full.hi - full.lo <= 2 * span || span <= 0) return full;
  return {std::max(full.lo, core.lo - 0.35 * span), std::min(full.hi, core.hi + 0.35 * span)};
}

// Cells of a grid: `count` cells in rows of `columns`, each cell_w × cell_h pixels, starting at
// (left, top). Cell i is at column i % columns, row i / columns.
struct Grid {
  int columns = 1;
  int cell_w = 1, cell_h = 1;
  int left = 0, top = 0;
  int x(std::size_t i) const {
    return left + static_cast<int>(i % static_cast<std::size_t>(columns)) * cell_w;
  }
  int y(std::size_t i) const {
    return top + static_cast<int>(i / static_cast<std::size_t>(columns)) * cell_h;
  }
  // The smallest near-square grid for `count` cells: columns = ceil(sqrt(count)).
  static int columns_for(std::size_t count) {
    int c = 1;
    while (static_cast<std::size_t>(c) * static_cast<std::size_t>(c) < count) ++c;
    return c;
  }
};

// Which instances to draw: `count` evenly spread over [0, total), in increasing order, never
// more than total.
inline std::vector<std::size_t> spread_subset(std::size_t total, std::size_t count) {
  count = std::min(count, total);
  std::vector<std::size_t> out;
  out.reserve(count);
  for (std::size_t k = 0; k < count; ++k) out.push_back(k * total / count);
  return out;
}

}  // namespace niff2::demo
