// Skinning palettes (palette.hpp): the inverse rest matrices, the Crowd's table of them, the
// block's post-pass. Baseline TU.
#include "crowd/palette.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace niff2::crowd {

namespace {

[[noreturn]] void singular(const char* what, double rest_frame, std::uint32_t node,
                           const char* why) {
  throw std::invalid_argument(std::string(what) + ": palette_rest_frame " +
                              std::to_string(rest_frame) + ": the world matrix of node " +
                              std::to_string(node) + " (Scene::nodes() order) " + why);
}

// The affine inverse of one 3×4 row-major matrix m (rows of [A | t]) into inv, in double; false
// when it has none (rest_inverse's test).
bool invert_affine(const float* m, double* inv) {
  double a[3][3], t[3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[r][c] = static_cast<double>(m[r * 4 + c]);
    t[r] = static_cast<double>(m[r * 4 + 3]);
  }
  // Cofactors: adj[c][r] = C[r][c].
  double adj[3][3];
  adj[0][0] = a[1][1] * a[2][2] - a[1][2] * a[2][1];
  adj[1][0] = a[1][2] * a[2][0] - a[1][0] * a[2][2];
  adj[2][0] = a[1][0] * a[2][1] - a[1][1] * a[2][0];
  adj[0][1] = a[0][2] * a[2][1] - a[0][1] * a[2][2];
  adj[1][1] = a[0][0] * a[2][2] - a[0][2] * a[2][0];
  adj[2][1] = a[0][1] * a[2][0] - a[0][0] * a[2][1];
  adj[0][2] = a[0][1] * a[1][2] - a[0][2] * a[1][1];
  adj[1][2] = a[0][2] * a[1][0] - a[0][0] * a[1][2];
  adj[2][2] = a[0][0] * a[1][1] - a[0][1] * a[1][0];
  const double det = (a[0][0] * adj[0][0] + a[0][1] * adj[1][0]) + a[0][2] * adj[2][0];
  double columns = 1;
  for (int c = 0; c < 3; ++c)
    columns *= std::sqrt((a[0][c] * a[0][c] + a[1][c] * a[1][c]) + a[2][c] * a[2][c]);
  // NaN (a zero column: 0 / 0, or a non-finite entry) fails too.
  if (!(std::abs(det) > 1e-6 * columns) || !std::isfinite(det)) return false;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) inv[r * 4 + c] = adj[r][c] / det;
    inv[r * 4 + 3] = -((inv[r * 4] * t[0] + inv[r * 4 + 1] * t[1]) + inv[r * 4 + 2] * t[2]);
  }
  return true;
}

}  // namespace

kernels::FloatBuffer rest_inverse(const ClipData& clip, double rest_frame,
                                  const simd::Implementation& kernels, const char* what) {
  if (!std::isfinite(rest_frame))
    throw std::invalid_argument(std::string(what) + ": palette_rest_frame is not finite");
  const Layout& layout = *clip.layout;
  const std::uint32_t nodes = layout.node_count;
  kernels::FloatBuffer out(rest_inverse_floats(nodes), 0.0f);
  if (nodes == 0) return out;
  // W(rest), as Evaluator::evaluate(rest_frame) computes it (3×4: the same bits as 4×4's rows).
  ScratchData scratch;
  std::vector<std::int32_t> cursors(layout.total_tracks());
  reset_cursors(clip, cursors.data());
  const std::vector<double> times(layout.file_count, rest_frame);
  std::vector<float> world(static_cast<std::size_t>(nodes) * 12);
  LaneJob job;
  job.layer[0] = {&clip, cursors.data(), times.data()};
  job.world = world.data();
  evaluate_block(layout, &job, 1, scratch, kernels, {false, WorldLayout::kRowMajor3x4});
  for (std::uint32_t n = 0; n < nodes; ++n) {
    double inv[12];
    if (!invert_affine(world.data() + static_cast<std::size_t>(n) * 12, inv))
      singular(what, rest_frame, n, "is singular at the rest frame: it has no inverse");
    float* group = out.data() + n / kPaletteGroup * kPaletteGroup * 12 + n % kPaletteGroup;
    for (int q = 0; q < 12; ++q) {
      const auto f = static_cast<float>(inv[q]);
      if (!std::isfinite(f))
        singular(what, rest_frame, n, "has an inverse beyond float's range at the rest frame");
      group[static_cast<std::size_t>(q) * kPaletteGroup] = f;
    }
  }
  return out;
}

void CrowdPalettes::prepare(const std::shared_ptr<const CompiledClip>& clip,
                            std::optional<double> rest_frame, const simd::Implementation& kernels,
                            const char* what) {
  if (!rest_frame) return;
  on_ = true;
  const ClipData& data = compiler::ClipAccess::data(*clip);
  if (clips_.find(&data) == clips_.end())
    clips_.emplace(&data, Entry{clip, rest_inverse(data, *rest_frame, kernels, what)});
}

const float* CrowdPalettes::inverse_of(const std::shared_ptr<const CompiledClip>& clip) const {
  return clips_.at(&compiler::ClipAccess::data(*clip)).inverse.data();
}

void CrowdPalettes::add(const std::shared_ptr<const CompiledClip>& clip) {
  if (on_) instances_.push_back(inverse_of(clip));
}

void CrowdPalettes::set(std::size_t instance, const std::shared_ptr<const CompiledClip>& clip) {
  if (on_) instances_.at(instance) = inverse_of(clip);
}

std::size_t CrowdPalettes::bytes() const {
  std::size_t n = instances_.size() * sizeof(const float*);
  for (const auto& [clip, entry] : clips_) n += entry.inverse.size() * sizeof(float);
  return n;
}

void write_palettes(const LaneJob* lanes, std::uint32_t n, std::uint32_t nodes,
                    float* const* staged, WorldWrite write, const simd::Implementation& kernels) {
  const bool rows = write.layout == WorldLayout::kRowMajor3x4;
  for (std::uint32_t l = 0; l < n; ++l) {
    PaletteArgs a;
    a.world = staged[l];
    a.rest_inverse = lanes[l].rest_inverse;
    a.out = rows && write.stream ? staged[l] : lanes[l].world;
    a.nodes = nodes;
    a.rows = rows;
    a.stream = write.stream && !rows;
    a.written = write.written;
    kernels.palette(a);
  }
}

}  // namespace niff2::crowd
