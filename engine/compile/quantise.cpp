// Step 5 of compile: quantised key records (quantise.hpp).
#include "compile/quantise.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "compile/world_error.hpp"
#include "kernels/kernels.hpp"

namespace niff2::compiler {

namespace {

constexpr std::uint32_t kMaxIndex = (1u << kQuantBits) - 1;
constexpr std::int32_t kMaxDiff = (1 << (kQuantDiffBits - 1)) - 1;

// Every segment's own bound (quantisation_within), at every time and not only at the frames the
// world check samples: a quarter of each component's tolerance.
bool segments_within(const TrackKeys& exact, const std::vector<Component>& decoded,
                     std::span<const Measure> measures) {
  const std::size_t m = decoded.size();
  std::vector<Polynomial> polys(m);
  std::vector<double> errors(m);
  for (std::size_t i = 0; i + 1 < exact.frames.size(); ++i) {
    const double d = double(exact.frames[i + 1]) - double(exact.frames[i]);
    for (std::size_t c = 0; c < m; ++c) {
      const Component& e = exact.components[c];
      const Component& q = decoded[c];
      polys[c] = kernels::segment_polynomial(interp::kHermite, exact.frames[i], exact.frames[i + 1],
                                             e.value[i], e.value[i + 1], e.diff[i], e.diff[i + 1]);
      errors[c] =
          std::max(std::fabs(q.value[i] - e.value[i]), std::fabs(q.value[i + 1] - e.value[i + 1])) +
          4.0 / 27 * d *
              (std::fabs(q.diff[i] - e.diff[i]) + std::fabs(q.diff[i + 1] - e.diff[i + 1]));
    }
    if (!quantisation_within(polys, errors, measures, d, kQuantisationShare / 2)) return false;
  }
  return true;
}

}  // namespace

QuantisedKeys quantise_keys(const std::vector<Component>& components) {
  const std::size_t m = components.size();
  const std::size_t n = m == 0 ? 0 : components[0].value.size();
  QuantisedKeys q;
  q.grids.assign(3 * m, 0.0f);
  q.index.assign(n * m, 0);
  q.diff.assign(n * m, 0);
  q.decoded = components;
  for (std::size_t c = 0; c < m; ++c) {
    const Component& k = components[c];
    float lo = static_cast<float>(k.value[0]), hi = lo;
    double largest_diff = 0;
    for (std::size_t i = 0; i < n; ++i) {
      lo = std::min(lo, static_cast<float>(k.value[i]));
      hi = std::max(hi, static_cast<float>(k.value[i]));
      largest_diff = std::max(largest_diff, std::fabs(k.diff[i]));
    }
    const float step =
        hi > lo ? static_cast<float>((double(hi) - double(lo)) / double(kMaxIndex)) : 0.0f;
    const float dstep = static_cast<float>(largest_diff / double(kMaxDiff));
    q.grids[c] = lo;
    q.grids[m + c] = step;
    q.grids[2 * m + c] = dstep;
    for (std::size_t i = 0; i < n; ++i) {
      const double at = step > 0 ? (k.value[i] - double(lo)) / double(step) : 0;
      const auto index =
          static_cast<std::uint32_t>(std::clamp(std::llround(at), 0ll, 1ll * kMaxIndex));
      const double d = dstep > 0 ? k.diff[i] / double(dstep) : 0;
      const auto diff =
          static_cast<std::int16_t>(std::clamp(std::llround(d), -1ll * kMaxDiff, 1ll * kMaxDiff));
      q.index[i * m + c] = index;
      q.diff[i * m + c] = diff;
      // What the kernels decode (crowd_bodies.hpp decode_keys): the same float operations.
      q.decoded[c].value[i] = lo + step * static_cast<float>(static_cast<std::int32_t>(index));
      q.decoded[c].diff[i] = dstep * static_cast<float>(diff);
    }
  }
  return q;
}

std::set<TrackId> choose_quantised(const Scene& scene, const SlotAssignment& slots,
                                   const std::array<bool, kRoleCount>& key_roles) {
  struct Candidate {
    NodeId node;  // one of the nodes whose spec writes it
    Role role;
    std::vector<Component> exact;
    std::vector<const void*> vectors;  // the key vectors it reads (track_key_vectors)
  };
  const std::size_t nodes = scene.nodes().size();
  LossyScene lossy(scene);
  std::map<TrackId, Candidate> candidates;
  std::vector<std::vector<TrackId>> of_node(nodes);
  std::set<const void*> kept_exact;  // key vectors of tracks that cannot be quantised
  for (NodeId v = 0; v < nodes; ++v) {
    const LocalSpec& spec = slots.spec[v];
    for (int r = 0; r < kRoleCount; ++r) {
      const Role role = static_cast<Role>(r);
      if (!key_roles[r] || !has_role(spec, role)) continue;
      const std::vector<const void*> vectors = track_key_vectors(spec, role);
      // A scalar track has no quantised class (8 bytes a key either way); the clip's constant 0
      // track of an absent Euler axis stays exact (it is 0 either way).
      if (quantised_class(key_class(role_class(role))) == key_class(role_class(role)) ||
          vectors.empty()) {
        kept_exact.insert(vectors.begin(), vectors.end());
        continue;
      }
      const TrackId id{spec.group, r};
      if (!candidates.count(id)) {
        TrackKeys keys = track_keys(spec, role);
        const QuantisedKeys q = quantise_keys(keys.components);
        const std::vector<Measure> measures = role_measures(role);
        if (!keys_representable(keys.frames, q.decoded, measures, 1 - kQuantisationShare) ||
            !segments_within(keys, q.decoded, measures)) {
          kept_exact.insert(vectors.begin(), vectors.end());
          continue;
        }
        store_track_keys(q.decoded, lossy.spec(v), role, lossy);
        candidates.emplace(id, Candidate{v, role, std::move(keys.components), vectors});
      }
      of_node[v].push_back(id);
    }
  }
  // Putting a track back exact puts back every candidate that shares one of its key vectors
  // (their lossy copies are the same vectors): all of them, transitively.
  std::map<const void*, std::vector<TrackId>> readers;
  for (const auto& [id, c] : candidates)
    for (const void* k : c.vectors) readers[k].push_back(id);
  auto revert = [&](const TrackId& first) {
    std::size_t n = 0;
    std::vector<TrackId> work{first};
    while (!work.empty()) {
      const TrackId id = work.back();
      work.pop_back();
      auto it = candidates.find(id);
      if (it == candidates.end()) continue;
      const Candidate c = std::move(it->second);
      candidates.erase(it);
      store_track_keys(c.exact, lossy.spec(c.node), c.role, lossy);
      ++n;
      for (const void* k : c.vectors)
        for (const TrackId& other : readers[k]) work.push_back(other);
    }
    return n;
  };
  for (const void* k : kept_exact)
    for (const TrackId& id : readers[k]) revert(id);
  if (candidates.empty()) return {};
  // What each node's world matrix depends on: itself and, transitively, the nodes of its edges,
  // and within an IK chain every node of it (Joint0's solve reads Joint1's scale and the
  // Effector's translation, which its edges do not name).
  std::vector<std::vector<NodeId>> before(nodes);
  for (const Dependency& e : scene.dependencies())
    if (e.from < nodes && e.to < nodes) before[e.to].push_back(e.from);
  for (const IkChain& chain : scene.chains()) {
    std::vector<NodeId> members = chain.reached;
    for (NodeId n : {chain.chain_root, chain.joint0, chain.joint1, chain.effector})
      if (n < nodes) members.push_back(n);
    for (NodeId a : members)
      for (NodeId b : members)
        if (a != b && a < nodes && b < nodes) before[a].push_back(b);
  }
  // The exact poses are kept for every frame: at most about kPoseBytes of them.
  constexpr std::size_t kPoseBytes = std::size_t{64} << 20;
  const std::size_t frame_limit = std::clamp<std::size_t>(
      kPoseBytes / (std::max<std::size_t>(nodes, 1) * sizeof(reference::NodePose)), 16,
      kQuantisationFrames);
  const std::vector<double> frames = error_sample_frames(scene, frame_limit);
  const auto exact = exact_poses(scene, frames);
  for (;;) {
    const std::vector<double> ratio = world_error_ratios(exact, lossy.scene(), frames);
    std::vector<char> seen(nodes, 0);
    std::vector<NodeId> stack;
    for (NodeId v = 0; v < ratio.size(); ++v)
      if (!(ratio[v] <= kQuantisationShare) && !seen[v]) seen[v] = 1, stack.push_back(v);
    if (stack.empty()) break;
    std::size_t reverted = 0;
    while (!stack.empty()) {
      const NodeId v = stack.back();
      stack.pop_back();
      for (const TrackId& id : of_node[v]) reverted += revert(id);
      for (NodeId u : before[v])
        if (!seen[u]) seen[u] = 1, stack.push_back(u);
    }
    if (reverted == 0) {  // over its share with nothing it depends on lossy: keep all exact
      while (!candidates.empty()) revert(candidates.begin()->first);
      break;
    }
  }
  std::set<TrackId> chosen;
  for (const auto& [id, candidate] : candidates) chosen.insert(id);
  return chosen;
}

}  // namespace niff2::compiler
