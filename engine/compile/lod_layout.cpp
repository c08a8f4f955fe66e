// Level of detail in the compiled clip (lod_layout.hpp, docs/lod.md).
#include "compile/lod_layout.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace niff2::compiler {

std::size_t LodTable::band(double distance) const {
  if (std::isnan(distance)) return bounds.size();
  // The first bound greater than d: d < bounds[j] and bounds[j - 1] <= d.
  return static_cast<std::size_t>(std::upper_bound(bounds.begin(), bounds.end(), distance) -
                                  bounds.begin());
}

LodTable lod_table(const Scene& scene) {
  LodTable t;
  const std::vector<double> bounds = lod_distances(scene);
  if (bounds.empty()) return t;
  const std::size_t n = scene.nodes().size();
  auto band_set = [&](double at) {
    const std::vector<bool> a = lod_active_nodes(scene, at);
    return std::vector<std::uint8_t>(a.begin(), a.end());
  };
  std::vector<std::uint8_t> previous = band_set(-std::numeric_limits<double>::infinity());
  t.active.assign(previous.begin(), previous.end());
  for (double b : bounds) {
    std::vector<std::uint8_t> s = band_set(b);
    if (s == previous) continue;  // the same set on both sides: no bound here
    t.bounds.push_back(b);
    t.active.insert(t.active.end(), s.begin(), s.end());
    previous = std::move(s);
  }
  if (t.bounds.empty()) return {};  // one set for every distance
  for (std::size_t j = 0; j < t.band_count(); ++j) {
    const auto* a = t.active.data() + j * n;
    t.full.push_back(std::all_of(a, a + n, [](std::uint8_t v) { return v != 0; }) ? 1 : 0);
  }
  return t;
}

namespace {

// A slot no node can be on for: what an IK node reads when its chain index is out of range.
constexpr std::int64_t kUnreadable = -2;

// The closure rule of a band, one home for lod_gap and lod_bands_closed: every slot a special
// node reads, in lod_gap's order, with what it is (a batched node reads its parent slot only,
// "the state"). kNoSlot reads nothing.
template <class F>
void special_reads(const Layout& full, const SpecialNode& s, F&& read) {
  read(s.parent_slot, "the parent state");
  for (std::int32_t t : s.target) read(t, "a constraint target");
  read(s.lookat_slot, "a billboard link");
  read(s.upper_slot, "a billboard link");
  if (s.kind != IkMode::kJoint0 && s.kind != IkMode::kJoint1 && s.kind != IkMode::kEffector) return;
  if (s.chain >= full.chains.size()) {
    read(kUnreadable, "the IK chain");
    return;
  }
  const ChainLayout& c = full.chains[s.chain];
  if (c.joint0_slot == kNoSlot) return;
  for (std::int64_t slot :
       {std::int64_t{c.root_slot}, std::int64_t{c.joint0_slot}, std::int64_t{c.joint1_slot},
        std::int64_t{c.effector_slot}, std::int64_t{c.goal_slot}, std::int64_t{c.plane_slot}})
    read(slot, "the IK chain");
}

}  // namespace

std::optional<LodGap> lod_gap(const Layout& full, std::span<const std::uint8_t> active,
                              std::span<std::uint8_t> slot_on) {
  // Per slot (and the root slot, always there): its node's flag.
  std::fill(slot_on.begin(), slot_on.end(), std::uint8_t{0});
  slot_on[full.root_slot()] = 1;
  for (const BatchedNode& b : full.batched) slot_on[b.slot] = active[b.node];
  for (const SpecialNode& s : full.special) slot_on[s.slot] = active[s.node];
  auto on = [&](std::int64_t slot) {
    return slot == kNoSlot || (slot != kUnreadable && slot_on[slot] != 0);
  };
  for (const Level& lv : full.levels) {
    for (std::uint32_t i = lv.batched_begin; i < lv.batched_end; ++i) {
      const BatchedNode& b = full.batched[i];
      if (active[b.node] && !on(b.parent_slot)) return LodGap{b.node, "the state"};
    }
    for (std::uint32_t i = lv.special_begin; i < lv.special_end; ++i) {
      const SpecialNode& s = full.special[i];
      if (!active[s.node]) continue;
      const char* gap = nullptr;  // the first read that is off
      special_reads(full, s, [&](std::int64_t slot, const char* what) {
        if (gap == nullptr && !on(slot)) gap = what;
      });
      if (gap != nullptr) return LodGap{s.node, gap};
    }
  }
  return std::nullopt;
}

bool lod_bands_closed(const Layout& full, std::span<const std::uint8_t> active, std::size_t bands,
                      std::span<std::uint64_t> node_bits, std::span<std::uint64_t> slot_bits) {
  constexpr std::size_t kWord = 64;
  constexpr std::uint64_t kAll = ~std::uint64_t{0};
  const std::size_t n = full.node_count;
  auto on = [&](std::int64_t slot) {
    return slot == kNoSlot ? kAll : slot == kUnreadable ? 0 : slot_bits[slot];
  };
  for (std::size_t first = 0; first < bands; first += kWord) {
    const std::size_t count = std::min(kWord, bands - first);
    std::fill_n(node_bits.begin(), n, std::uint64_t{0});
    for (std::size_t b = 0; b < count; ++b) {
      const std::uint8_t* a = active.data() + (first + b) * n;
      for (std::size_t v = 0; v < n; ++v)
        node_bits[v] |= static_cast<std::uint64_t>(a[v] != 0) << b;
    }
    std::fill(slot_bits.begin(), slot_bits.end(), std::uint64_t{0});
    slot_bits[full.root_slot()] = kAll;
    for (const BatchedNode& b : full.batched) slot_bits[b.slot] = node_bits[b.node];
    for (const SpecialNode& s : full.special) slot_bits[s.slot] = node_bits[s.node];
    // The bands in which an active node reads an inactive slot (lod_gap's rule, in any order).
    std::uint64_t open = 0;
    for (const BatchedNode& b : full.batched) open |= node_bits[b.node] & ~on(b.parent_slot);
    for (const SpecialNode& s : full.special) {
      std::uint64_t read = kAll;
      special_reads(full, s, [&](std::int64_t slot, const char*) { read &= on(slot); });
      open |= node_bits[s.node] & ~read;
    }
    if (open != 0) return false;
  }
  return true;
}

ReducedLayout reduce_layout(const Layout& full, std::span<const std::uint8_t> active) {
  if (active.size() != full.node_count) throw std::logic_error("reduce_layout: one flag a node");
  std::vector<std::uint8_t> slot_on(static_cast<std::size_t>(full.padded_slots) + 1, 0);
  if (const auto gap = lod_gap(full, active, slot_on))
    throw std::logic_error("reduce_layout: active node " + std::to_string(gap->node) + " reads " +
                           gap->what + " of an inactive node");
  auto on = [&](std::int64_t slot) { return slot == kNoSlot || slot_on[slot] != 0; };

  auto layout = std::make_shared<Layout>(full);
  Layout& r = *layout;
  r.sections.clear();
  for (const Section& sec : full.sections)
    for (std::uint32_t i = 0; i < sec.count;) {
      if (!on(sec.slot_begin + i)) {
        ++i;
        continue;
      }
      std::uint32_t j = i;
      while (j < sec.count && on(sec.slot_begin + j)) ++j;
      Section part = sec;
      part.track_begin = sec.track_begin + i;
      part.slot_begin = sec.slot_begin + i;
      part.count = j - i;
      r.sections.push_back(part);
      i = j;
    }
  r.rotations.clear();
  for (const RotationRun& run : full.rotations)
    for (std::uint32_t i = 0; i < run.count;) {
      if (!on(run.slot_begin + i)) {
        ++i;
        continue;
      }
      std::uint32_t j = i;
      while (j < run.count && on(run.slot_begin + j)) ++j;
      RotationRun part = run;
      part.slot_begin = run.slot_begin + i;
      part.count = j - i;
      r.rotations.push_back(part);
      i = j;
    }
  r.batched.clear();
  r.special.clear();
  r.levels.clear();
  for (const Level& lv : full.levels) {
    Level out;
    out.batched_begin = static_cast<std::uint32_t>(r.batched.size());
    for (std::uint32_t i = lv.batched_begin; i < lv.batched_end; ++i) {
      const BatchedNode& b = full.batched[i];
      if (active[b.node]) r.batched.push_back(b);
    }
    out.batched_end = static_cast<std::uint32_t>(r.batched.size());
    out.special_begin = static_cast<std::uint32_t>(r.special.size());
    for (std::uint32_t i = lv.special_begin; i < lv.special_end; ++i) {
      const SpecialNode& s = full.special[i];
      if (active[s.node]) r.special.push_back(s);
    }
    out.special_end = static_cast<std::uint32_t>(r.special.size());
    if (out.batched_end > out.batched_begin || out.special_end > out.special_begin)
      r.levels.push_back(out);
  }
  ReducedLayout out;
  out.written.assign(active.begin(), active.end());
  out.active_nodes = static_cast<std::uint32_t>(std::count(active.begin(), active.end(), 1));
  // Every node is in one list; a set that names a node of neither would leave it unwritten.
  if (r.batched.size() + r.special.size() != out.active_nodes)
    throw std::logic_error("reduce_layout: an active node has no schedule entry");
  out.layout = std::move(layout);
  return out;
}

}  // namespace niff2::compiler
