#include "demo_draw.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include "demo_bones.hpp"
#include "niff2/reference.hpp"

namespace niff2::demo {
namespace {

const Rgb kBackground{246, 244, 238}, kInk{40, 40, 48}, kLeft{38, 92, 204}, kRight{206, 58, 44},
    kHelper{150, 150, 150}, kGround{205, 200, 188}, kCellLine{228, 225, 216};
constexpr int kHeader = 44, kFooter = 22, kLabel = 14;

Rgb mix(Rgb a, Rgb b, double t) {  // a + t (b − a)
  auto m = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround(x + t * (y - x)));
  };
  return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

// The nodes of the scene as drawn: positions per instance, and which nodes are skeletal (have a
// parent or a child) rather than helpers.
class Figures {
 public:
  Figures(const Scene& scene, const Crowd& crowd, const std::vector<float>& worlds)
      : scene_(scene), crowd_(crowd), worlds_(worlds), has_child_(scene.nodes().size(), 0) {
    for (const auto& n : scene.nodes())
      if (n.parent != kNoNode) has_child_[n.parent] = 1;
  }
  std::size_t nodes() const { return has_child_.size(); }
  const SceneNode& node(std::size_t n) const { return scene_.nodes()[n]; }
  bool skeletal(std::size_t n) const { return node(n).parent != kNoNode || has_child_[n]; }
  Vec3 position(std::size_t instance, std::size_t n) const {
    const std::size_t at = crowd_.world_offset(instance) + n * 16 + 12;
    return {worlds_[at], worlds_[at + 1], worlds_[at + 2]};
  }
  // A node by name, kNoNode when there is none.
  NodeId find(const std::string& name) const {
    NodeId found = kNoNode;
    for (std::size_t n = 0; n < nodes(); ++n)
      if (node(n).name == name) found = static_cast<NodeId>(n);
    return found;
  }

 private:
  const Scene& scene_;
  const Crowd& crowd_;
  const std::vector<float>& worlds_;
  std::vector<char> has_child_;
};

// Screen extent and depth range of every drawn figure (they share one origin: the crowd is laid
// out by the grid), robust to a few far nodes; and the ground height, the lowest joint.
struct Framing {
  Extent x, y, depth;
  double ground = 0;
};

Framing frame_figures(const Figures& figures, const std::vector<std::size_t>& subset,
                      const Camera& cam) {
  std::vector<double> xs, ys, ds, heights;
  for (std::size_t inst : subset)
    for (std::size_t n = 0; n < figures.nodes(); ++n) {
      if (!figures.skeletal(n)) continue;
      const auto p = figures.position(inst, n);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
      const auto q = cam.project(p);
      xs.push_back(q.x);
      ys.push_back(q.y);
      ds.push_back(q.depth);
      heights.push_back(p[1]);
    }
  return {robust_extent(xs), robust_extent(ys), robust_extent(ds), robust_extent(heights).lo};
}

// The grid: small cells for many figures, larger when few are drawn.
struct Layout {
  PictureInfo info;
  Grid grid;
};

Layout layout_for(std::size_t count) {
  PictureInfo info;
  info.drawn = count;
  info.columns = Grid::columns_for(count);
  info.rows = static_cast<int>((count + static_cast<std::size_t>(info.columns) - 1) /
                               static_cast<std::size_t>(info.columns));
  const int cell_h = count <= 4 ? 420 : count <= 16 ? 280 : 190;
  const int cell_w = cell_h * 15 / 19;
  info.width = std::max(info.columns * cell_w, 720);
  info.height = kHeader + info.rows * cell_h + kFooter;
  return {info,
          Grid{info.columns, cell_w, cell_h, (info.width - info.columns * cell_w) / 2, kHeader}};
}

// World to pixels in one cell: the framing's centre at the cell's middle (below its label).
struct CellView {
  double mx, my, cx, cy, scale;
  std::pair<double, double> to_px(const Projected& q) const {
    return {mx + (q.x - cx) * scale, my - (q.y - cy) * scale};
  }
};

// The ground under a figure: a 0.8 m × 1 m rectangle at the lowest joint's height, centred under
// its root.
void draw_ground(Canvas& c, const Camera& cam, const CellView& view, Vec3 root, double ground) {
  const double gx = std::isfinite(root[0]) ? root[0] : 0, gz = std::isfinite(root[2]) ? root[2] : 0;
  const Vec3 corners[4] = {{gx - 0.4, ground, gz - 0.5},
                           {gx + 0.4, ground, gz - 0.5},
                           {gx + 0.4, ground, gz + 0.5},
                           {gx - 0.4, ground, gz + 0.5}};
  for (int i = 0; i < 4; ++i) {
    const auto [ax, ay] = view.to_px(cam.project(corners[i]));
    const auto [bx, by] = view.to_px(cam.project(corners[(i + 1) % 4]));
    c.line(ax, ay, bx, by, kGround, 1.2);
  }
}

// Bones far to near, so the near side is drawn over the far side.
void draw_bones(Canvas& c, const Figures& figures, std::size_t inst, const Camera& cam,
                const CellView& view, const Extent& depth) {
  struct Segment {
    double depth;
    double ax, ay, bx, by;
    Rgb color;
    double width;
  };
  std::vector<Segment> segs;
  for (std::size_t n = 0; n < figures.nodes(); ++n) {
    const auto& node = figures.node(n);
    if (node.parent == kNoNode) continue;
    const auto qa = cam.project(figures.position(inst, node.parent));
    const auto qb = cam.project(figures.position(inst, n));
    const auto [ax, ay] = view.to_px(qa);
    const auto [bx, by] = view.to_px(qb);
    const bool left = is_left(node.name), right = is_right(node.name);
    const double d = (qa.depth + qb.depth) / 2;
    const double near = depth.hi > depth.lo ? (d - depth.lo) / (depth.hi - depth.lo) : 1;
    const Rgb col = mix(left    ? kLeft
                        : right ? kRight
                                : kInk,
                        kBackground, 0.45 * (1 - std::clamp(near, 0.0, 1.0)));
    segs.push_back({d, ax, ay, bx, by, col, !left && !right ? 3.0 : 2.2});
  }
  std::sort(segs.begin(), segs.end(),
            [](const Segment& a, const Segment& b) { return a.depth < b.depth; });
  for (const Segment& s : segs) {
    c.line(s.ax, s.ay, s.bx, s.by, s.color, s.width);
    c.disc(s.bx, s.by, 1.6, s.color);
  }
}

// A circle through the two head nodes.
void draw_head(Canvas& c, std::pair<double, double> head, std::pair<double, double> top) {
  const auto [hx, hy] = head;
  const auto [tx, ty] = top;
  const double r = std::hypot(tx - hx, ty - hy) / 2;
  const double ccx = (hx + tx) / 2, ccy = (hy + ty) / 2;
  const int steps = 24;
  for (int i = 0; i < steps; ++i) {
    const double a0 = 2 * 3.14159265358979 * i / steps, a1 = 2 * 3.14159265358979 * (i + 1) / steps;
    c.line(ccx + r * std::cos(a0), ccy + r * std::sin(a0), ccx + r * std::cos(a1),
           ccy + r * std::sin(a1), kInk, 1.6);
  }
}

// Helper nodes (no parent, no children: constraint and IK targets) as small grey dots, only
// inside the figure's cell.
void draw_helpers(Canvas& c, const Figures& figures, std::size_t inst, const Camera& cam,
                  const CellView& view, int ox, int oy, int cell_w, int cell_h) {
  for (std::size_t n = 0; n < figures.nodes(); ++n) {
    if (figures.skeletal(n)) continue;
    const auto [hx, hy] = view.to_px(cam.project(figures.position(inst, n)));
    if (hx >= ox && hx < ox + cell_w && hy >= oy + kLabel && hy < oy + cell_h)
      c.disc(hx, hy, 1.4, kHelper);
  }
}

void draw_header_and_legend(Canvas& c, const PictureInfo& info, std::size_t crowd_size, double yaw,
                            double pitch, const std::string& title) {
  c.text(8, 6, title, kInk, 2);
  std::ostringstream sub;
  sub << info.drawn << " of " << crowd_size << " instances drawn"
      << (info.drawn < crowd_size ? " (evenly spread)" : "") << "; orthographic view, yaw " << yaw
      << ", pitch " << pitch;
  c.text(8, 26, sub.str(), {100, 100, 100}, 1);
  const int fy = info.height - kFooter + 6;
  int fx = 8;
  fx += c.text(fx, fy, "bones: ", kInk, 1);
  fx += c.text(fx, fy, "left ", kLeft, 1);
  fx += c.text(fx, fy, "right ", kRight, 1);
  fx += c.text(fx, fy, "centre; ", kInk, 1);
  c.text(fx, fy, "grey dots: constraint and IK targets; far-side bones paler", kHelper, 1);
}

}  // namespace

Picture draw_crowd(const Scene& scene, const Crowd& crowd, const std::vector<float>& worlds,
                   const std::vector<std::size_t>& subset, ClipRange range, double yaw,
                   double pitch, const std::string& title) {
  const Figures figures(scene, crowd, worlds);
  const Camera cam = Camera::from_angles(yaw, pitch);
  const Framing framing = frame_figures(figures, subset, cam);
  const Layout layout = layout_for(subset.size());
  const Grid& grid = layout.grid;
  const int cell_w = grid.cell_w, cell_h = grid.cell_h;
  const double span_x = std::max(framing.x.hi - framing.x.lo, 1e-6),
               span_y = std::max(framing.y.hi - framing.y.lo, 1e-6);
  const double scale = std::min((cell_w - 16) / span_x, (cell_h - 16 - kLabel) / span_y);
  const double cx = (framing.x.lo + framing.x.hi) / 2, cy = (framing.y.lo + framing.y.hi) / 2;

  Picture pic{layout.info, Canvas(layout.info.width, layout.info.height, kBackground)};
  Canvas& c = pic.canvas;
  // The head outline needs both nodes (the biped has them).
  const NodeId head = figures.find("Head"), head_top = figures.find("HeadTop");
  for (std::size_t k = 0; k < subset.size(); ++k) {
    const std::size_t inst = subset[k];
    const int ox = grid.x(k), oy = grid.y(k);
    const CellView view{ox + cell_w / 2.0, oy + kLabel + (cell_h - kLabel) / 2.0, cx, cy, scale};
    c.clear_clip();
    c.line(ox + 0.5, oy + 0.5, ox + cell_w - 0.5, oy + 0.5, kCellLine, 1);
    c.line(ox + 0.5, oy + 0.5, ox + 0.5, oy + cell_h - 0.5, kCellLine, 1);
    draw_ground(c, cam, view, figures.position(inst, 0), framing.ground);

    c.set_clip(ox + 1, oy + kLabel, ox + cell_w, oy + cell_h);  // a figure stays in its cell
    draw_bones(c, figures, inst, cam, view, framing.depth);
    if (head != kNoNode && head_top != kNoNode)
      draw_head(c, view.to_px(cam.project(figures.position(inst, head))),
                view.to_px(cam.project(figures.position(inst, head_top))));
    draw_helpers(c, figures, inst, cam, view, ox, oy, cell_w, cell_h);
    c.clear_clip();

    char label[64];
    std::snprintf(label, sizeof label, "#%zu  frame %.1f", inst,
                  wrap_time(crowd.time(inst), range));
    c.text(ox + 4, oy + 4, label, {110, 110, 110}, 1);
  }
  draw_header_and_legend(c, pic.info, crowd.size(), yaw, pitch, title);
  return pic;
}

}  // namespace niff2::demo
