// What lossy keys cost in world space (world_error.hpp).
#include "compile/world_error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace niff2::compiler {

namespace {

std::vector<File> copy_files(const Scene& exact) {
  std::vector<File> files;
  files.reserve(exact.file_count());
  for (std::size_t i = 0; i < exact.file_count(); ++i) files.push_back(exact.file(i));
  return files;
}

std::vector<SceneFile> scene_files(const std::vector<File>& files, const Scene& exact) {
  std::vector<SceneFile> out;
  out.reserve(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) out.push_back({&files[i], exact.file_name(i)});
  return out;
}

bool is_key_vector_of(const ChannelBlock& cb, const void* keys) {
  const void* vectors[] = {&cb.rotate_axis,  &cb.rotate_x,       &cb.rotate_y,
                           &cb.rotate_z,     &cb.translation,    &cb.orientation_xy,
                           &cb.unique_scale, &cb.classical_scale};
  return std::find(std::begin(vectors), std::end(vectors), keys) != std::end(vectors);
}

template <std::size_t N>
void add_key_frames(const std::vector<Key<N>>* keys, std::vector<double>& frames) {
  if (!keys) return;
  for (const Key<N>& k : *keys) frames.push_back(k.key);
}

}  // namespace

LossyScene::LossyScene(const Scene& exact)
    : files_(copy_files(exact)), scene_(scene_files(files_, exact)) {}

void LossyScene::check_owned(const void* keys) const {
  if (keys)
    for (const File& f : files_)
      if (const AnimList* anims = f.anims())
        for (const AnimGroup& g : anims->elements)
          if (g.channels && is_key_vector_of(*g.channels, keys)) return;
  throw std::invalid_argument("LossyScene::mutable_keys: not a key vector of this scene's copies");
}

double world_error_ratio(double lossy, double exact) {
  // As testlib's tolerance_excess: the arithmetic would give NaN, which passes every bound.
  if (!std::isfinite(lossy) || !std::isfinite(exact)) {
    const bool same = std::isnan(lossy) ? std::isnan(exact) : lossy == exact;
    return same ? 0 : kNonFiniteRatio;
  }
  return std::abs(lossy - exact) / (1e-4 * std::max(1.0, std::abs(exact)));
}

std::vector<std::vector<reference::NodePose>> exact_poses(const Scene& exact,
                                                          std::span<const double> frames) {
  std::vector<std::vector<reference::NodePose>> poses;
  poses.reserve(frames.size());
  for (double frame : frames) poses.push_back(reference::evaluate(exact, frame));
  return poses;
}

std::vector<double> world_error_ratios(const Scene& exact, const Scene& lossy,
                                       std::span<const double> frames) {
  if (exact.nodes().size() != lossy.nodes().size())
    throw std::invalid_argument("world_error_ratios: the scenes have different nodes");
  return world_error_ratios(exact_poses(exact, frames), lossy, frames);
}

std::vector<double> world_error_ratios(std::span<const std::vector<reference::NodePose>> exact,
                                       const Scene& lossy, std::span<const double> frames) {
  if (exact.size() != frames.size())
    throw std::invalid_argument("world_error_ratios: one exact pose a frame");
  std::vector<double> ratios(lossy.nodes().size(), 0.0);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (exact[f].size() != ratios.size())
      throw std::invalid_argument("world_error_ratios: the scenes have different nodes");
    const std::vector<reference::NodePose> pose = reference::evaluate(lossy, frames[f]);
    for (std::size_t n = 0; n < ratios.size(); ++n)
      for (std::size_t e = 0; e < 16; ++e)
        ratios[n] = std::max(ratios[n], world_error_ratio(pose[n].world[e], exact[f][n].world[e]));
  }
  return ratios;
}

std::vector<double> error_sample_frames(const Scene& scene, std::size_t limit) {
  std::vector<double> keys;
  for (const SceneNode& node : scene.nodes()) {
    const LocalSpec s = node_spec(node);  // a NIFF 1.0 spec names no key vectors
    add_key_frames(s.translation, keys);
    add_key_frames(s.unique_scale, keys);
    add_key_frames(s.classical_scale, keys);
    for (const auto* a : s.angle) add_key_frames(a, keys);
    add_key_frames(s.rotate_axis, keys);
    add_key_frames(s.orientation_xy, keys);
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  std::vector<double> frames;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    frames.push_back(keys[i]);
    if (i + 1 == keys.size()) break;
    const double step = (keys[i + 1] - keys[i]) / 3;
    frames.push_back(keys[i] + step);
    frames.push_back(keys[i] + 2 * step);
  }
  if (frames.size() <= limit) return frames;

  // Index i·(n−1)/(limit−1), rounded: strictly increasing (the step exceeds 1), from the first
  // to the last.
  std::vector<double> thinned;
  thinned.reserve(limit);
  const std::size_t n = frames.size();
  for (std::size_t i = 0; i < limit; ++i)
    thinned.push_back(limit == 1 ? frames[0]
                                 : frames[(i * (n - 1) + (limit - 1) / 2) / (limit - 1)]);
  return thinned;
}

}  // namespace niff2::compiler
