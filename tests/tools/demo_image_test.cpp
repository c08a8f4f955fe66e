// The drawing helpers of `niff2 demo` (tools/niff2/demo_image.hpp): clipping of every drawing
// call, line coverage, text, the orthographic camera, the grid and the drawn subset.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "tools/niff2/demo_image.hpp"

namespace niff2::demo {
namespace {

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};

int changed(const Canvas& c) {
  int n = 0;
  for (int y = 0; y < c.height(); ++y)
    for (int x = 0; x < c.width(); ++x) n += c.at(x, y) != kWhite;
  return n;
}

TEST(DemoCanvas, HorizontalLineCoversItsPixelsAndNothingFar) {
  Canvas c(40, 30, kWhite);
  c.line(5.5, 10.5, 30.5, 10.5, kBlack, 1.0);
  for (int x = 5; x <= 30; ++x) EXPECT_EQ(c.at(x, 10), kBlack) << x;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      if (y < 9 || y > 11 || x < 4 || x > 31) {
        EXPECT_EQ(c.at(x, y), kWhite) << x << "," << y;
      }
}

TEST(DemoCanvas, DiagonalLineTouchesOnlyPixelsNearTheSegment) {
  Canvas c(64, 64, kWhite);
  const double ax = 10, ay = 12, bx = 50, by = 40, width = 2.5;
  c.line(ax, ay, bx, by, kBlack, width);
  int dark = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const double px = x + 0.5 - ax, py = y + 0.5 - ay, dx = bx - ax, dy = by - ay;
      const double t = std::clamp((px * dx + py * dy) / (dx * dx + dy * dy), 0.0, 1.0);
      const double dist = std::hypot(px - t * dx, py - t * dy);
      if (c.at(x, y) != kWhite) {
        EXPECT_LT(dist, width / 2 + 0.5) << x << "," << y;
      }
      if (dist < width / 2 - 0.5) {
        EXPECT_EQ(c.at(x, y), kBlack) << x << "," << y;  // fully covered
        ++dark;
      }
    }
  EXPECT_GT(dark, 40);
}

TEST(DemoCanvas, EveryCallClipsToTheCanvas) {
  Canvas c(16, 12, kWhite);
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.line(-100, -100, -20, -5, kBlack, 3);  // entirely outside
  c.line(nan, 2, 5, 5, kBlack, 3);         // not finite: nothing
  c.line(1, 1, inf, 5, kBlack, 3);
  c.line(1, 1, 5, 5, kBlack, nan);
  c.disc(1e12, -1e12, 5, kBlack);
  c.blend(-1, 0, kBlack, 1);
  c.blend(16, 11, kBlack, 1);
  c.fill_rect(20, 20, 40, 40, kBlack);
  EXPECT_EQ(changed(c), 0);
  EXPECT_EQ(c.pixels().size(), 16u * 12u * 3u);

  // Crossing the whole canvas from far outside: the row it crosses, clipped.
  c.line(-1e9, 6.5, 1e9, 6.5, kBlack, 1.0);
  for (int x = 0; x < 16; ++x) EXPECT_EQ(c.at(x, 6), kBlack);
  // Only the rows within half a pixel plus the anti-aliasing fringe (5..7) are touched.
  for (int y = 0; y < 12; ++y)
    if (y < 5 || y > 7) {
      for (int x = 0; x < 16; ++x) EXPECT_EQ(c.at(x, y), kWhite);
    }

  Canvas d(8, 8, kWhite);
  d.fill_rect(-5, -5, 3, 2, kBlack);
  EXPECT_EQ(changed(d), 3 * 2);
  EXPECT_EQ(d.at(2, 1), kBlack);
  EXPECT_EQ(d.at(3, 1), kWhite);
  EXPECT_EQ(d.at(-1, 0), Rgb{});  // outside reads as black, never out of bounds
}

TEST(DemoCanvas, ClipRectLimitsEveryWrite) {
  Canvas c(10, 10, kWhite);
  c.set_clip(2, 3, 6, 5);  // 4 × 2 pixels
  c.fill_rect(-100, -100, 100, 100, kBlack);
  c.line(-5, 4, 50, 4, kBlack, 9);
  c.disc(0, 0, 50, kBlack);
  c.text(0, 0, "XXXXXXXX", kBlack, 4);
  EXPECT_EQ(changed(c), 8);
  EXPECT_EQ(c.at(2, 3), kBlack);
  EXPECT_EQ(c.at(5, 4), kBlack);
  EXPECT_EQ(c.at(6, 4), kWhite);
  EXPECT_EQ(c.at(2, 5), kWhite);
  c.set_clip(-50, -50, 500, 500);  // clamped to the canvas
  c.fill_rect(0, 0, 10, 10, kBlack);
  EXPECT_EQ(changed(c), 100);
  c.clear_clip();
  EXPECT_TRUE(c.writable(9, 9));
  EXPECT_FALSE(c.writable(10, 9));
}

TEST(DemoCanvas, BlendMixesByAlpha) {
  Canvas c(2, 1, kWhite);
  c.blend(0, 0, kBlack, 0.5);
  EXPECT_NEAR(c.at(0, 0).r, 128, 1);
  c.blend(1, 0, Rgb{255, 0, 0}, 2.0);  // clamped to 1
  EXPECT_EQ(c.at(1, 0), (Rgb{255, 0, 0}));
  EXPECT_TRUE(Canvas(0, 0, kWhite).pixels().empty());
}

TEST(DemoCanvas, TextDrawsInsideItsBox) {
  Canvas c(200, 40, kWhite);
  const int w = c.text(10, 10, "niff2 42", kBlack, 2);
  EXPECT_GT(w, 40);
  int left = 1000, right = -1, top = 1000, bottom = -1;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 200; ++x)
      if (c.at(x, y) != kWhite) {
        left = std::min(left, x), right = std::max(right, x);
        top = std::min(top, y), bottom = std::max(bottom, y);
      }
  EXPECT_GE(left, 10);
  EXPECT_LE(right, 10 + w);
  EXPECT_GE(top, 10);
  EXPECT_LE(bottom, 10 + 2 * 12);
  EXPECT_GT(changed(c), 50);
  Canvas d(10, 10, kWhite);
  d.text(-500, 500, "off the canvas", kBlack, 3);  // clipped
  EXPECT_EQ(changed(d), 0);
}

TEST(DemoCamera, FrontSideAndTopViews) {
  const Camera front = Camera::from_angles(0, 0);
  const Projected p = front.project({1, 2, 3});
  EXPECT_NEAR(p.x, 1, 1e-12);
  EXPECT_NEAR(p.y, 2, 1e-12);
  EXPECT_NEAR(p.depth, 3, 1e-12);

  const Camera side = Camera::from_angles(-90, 0);  // walking direction +Z to the right
  EXPECT_NEAR(side.project({0, 0, 1}).x, 1, 1e-12);
  EXPECT_NEAR(side.project({0, 1, 0}).y, 1, 1e-12);
  EXPECT_NEAR(side.project({1, 0, 0}).depth, -1, 1e-12);  // the camera is on the −X side

  const Camera above = Camera::from_angles(0, 30);
  EXPECT_NEAR(above.project({0, 1, 0}).y, std::cos(30 * 3.14159265358979323846 / 180), 1e-12);
  EXPECT_LT(above.project({0, 0, 1}).y, 0);  // nearer points sit lower on the screen
}

TEST(DemoCamera, BasisIsRightHandedOrthonormal) {
  for (double yaw : {-170.0, -60.0, 0.0, 33.0, 120.0})
    for (double pitch : {-80.0, -10.0, 0.0, 12.0, 89.0}) {
      const Camera c = Camera::from_angles(yaw, pitch);
      auto dot = [](const Vec3& a, const Vec3& b) {
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
      };
      EXPECT_NEAR(dot(c.right, c.right), 1, 1e-12);
      EXPECT_NEAR(dot(c.up, c.up), 1, 1e-12);
      EXPECT_NEAR(dot(c.toward_viewer, c.toward_viewer), 1, 1e-12);
      EXPECT_NEAR(dot(c.right, c.up), 0, 1e-12);
      EXPECT_NEAR(dot(c.right, c.toward_viewer), 0, 1e-12);
      const Vec3 x{c.right[1] * c.up[2] - c.right[2] * c.up[1],
                   c.right[2] * c.up[0] - c.right[0] * c.up[2],
                   c.right[0] * c.up[1] - c.right[1] * c.up[0]};
      EXPECT_NEAR(dot(x, c.toward_viewer), 1, 1e-12);  // right × up = toward the viewer
      EXPECT_GE(c.up[1], 0);                           // world up is never upside down
      // Lengths along the view plane are kept (orthographic, no foreshortening of x, y).
      const Projected q = c.project({3 * c.right[0] + 4 * c.up[0], 3 * c.right[1] + 4 * c.up[1],
                                     3 * c.right[2] + 4 * c.up[2]});
      EXPECT_NEAR(q.x, 3, 1e-12);
      EXPECT_NEAR(q.y, 4, 1e-12);
    }
}

TEST(DemoLayout, RobustExtentIgnoresAFewFarPoints) {
  std::vector<double> v;
  for (int i = 0; i <= 100; ++i) v.push_back(i);
  Extent e = robust_extent(v);
  EXPECT_EQ(e.lo, 0);
  EXPECT_EQ(e.hi, 100);
  v.push_back(1e6);  // one far node
  v.push_back(std::numeric_limits<double>::quiet_NaN());
  e = robust_extent(v);
  EXPECT_EQ(e.lo, 0);
  EXPECT_GT(e.hi, 95);
  EXPECT_LT(e.hi, 140);
  e = robust_extent({});
  EXPECT_EQ(e.lo, 0);
  EXPECT_EQ(e.hi, 0);
  e = robust_extent({3, 3, 3});
  EXPECT_EQ(e.lo, 3);
  EXPECT_EQ(e.hi, 3);
}

TEST(DemoLayout, GridAndSubset) {
  EXPECT_EQ(Grid::columns_for(1), 1);
  EXPECT_EQ(Grid::columns_for(64), 8);
  EXPECT_EQ(Grid::columns_for(65), 9);
  const Grid g{8, 150, 190, 10, 40};
  EXPECT_EQ(g.x(0), 10);
  EXPECT_EQ(g.y(0), 40);
  EXPECT_EQ(g.x(9), 10 + 150);
  EXPECT_EQ(g.y(9), 40 + 190);

  const auto s = spread_subset(4096, 64);
  ASSERT_EQ(s.size(), 64u);
  EXPECT_EQ(s.front(), 0u);
  EXPECT_EQ(s.back(), 4032u);
  EXPECT_TRUE(std::is_sorted(s.begin(), s.end()));
  EXPECT_EQ(std::set<std::size_t>(s.begin(), s.end()).size(), 64u);
  const auto all = spread_subset(10, 64);
  ASSERT_EQ(all.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(all[i], i);
  EXPECT_TRUE(spread_subset(0, 64).empty());
}

}  // namespace
}  // namespace niff2::demo
