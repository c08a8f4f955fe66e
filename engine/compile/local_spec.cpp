// Step 1 of compile: a node's LocalSpec from reference::local_sources (local_spec.hpp).
#include "compile/local_spec.hpp"

#include "kernels/kernels.hpp"
#include "reference/rules.hpp"

namespace niff2::compiler {

namespace {

template <std::size_t A, std::size_t B>
bool same_frames(const std::vector<Key<A>>& a, const std::vector<Key<B>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].key != b[i].key) return false;
  return true;
}

std::uint8_t euler_order_of(u32 word) {
  return static_cast<std::uint8_t>(kernels::euler_order_from_word(word));  // invalid: XYZ (§2)
}

// Decides which channels share a track.
void choose_merge(LocalSpec& s) {
  if (s.rotation != RotationKind::kEuler) return;
  const std::vector<AngleKey>* reference_axis = nullptr;
  for (const auto* a : s.angle) {
    if (!a) continue;
    if (reference_axis && !same_frames(*reference_axis, *a)) return;
    reference_axis = a;
  }
  s.merge = Merge::kEuler;
  if (!s.translation || !same_frames(*s.translation, *reference_axis)) return;
  const std::vector<Vec3Key>* scale = s.unique_scale ? s.unique_scale : s.classical_scale;
  if (!scale) {
    s.merge = Merge::kTranslationEuler;
  } else if (same_frames(*scale, *reference_axis)) {
    s.merge = Merge::kTranslationEulerScale;
  }
}

// The channel path: the channels reference::local_sources chose, as tracks.
LocalSpec channel_spec(const AnimGroup& g, const reference::LocalSources& sources) {
  const ChannelBlock& cb = *g.channels;
  LocalSpec s;
  s.source = Source::kChannels;
  s.group = &g;
  if (sources.translation) {
    s.translation = &cb.translation;
    s.flags |= kHasTranslation;
  }
  switch (sources.rotation) {
    case reference::RotationSource::kRotateAxis:
      s.rotation = RotationKind::kAxis;
      s.rotate_axis = &cb.rotate_axis;
      break;
    case reference::RotationSource::kOrientationXY:
      s.rotation = RotationKind::kOxy;
      s.orientation_xy = &cb.orientation_xy;
      break;
    case reference::RotationSource::kEuler: {
      const std::vector<AngleKey>* keys[3] = {&cb.rotate_x, &cb.rotate_y, &cb.rotate_z};
      for (std::size_t k = 0; k < 3; ++k)
        if (sources.euler_axes[k]) s.angle[k] = keys[k];
      s.rotation = RotationKind::kEuler;
      s.euler_order = euler_order_of(g.rot_order);
      break;
    }
    case reference::RotationSource::kNone:
      break;
  }
  if (s.rotation != RotationKind::kNone) s.flags |= kHasRotation;
  if (sources.scale == reference::ScaleSource::kUnique) {
    s.unique_scale = &cb.unique_scale;
    s.flags |= kHasUniqueScale;
  } else if (sources.scale == reference::ScaleSource::kClassical) {
    s.classical_scale = &cb.classical_scale;
    s.flags |= kHasClassicalScale;
  }
  if (s.flags == 0) return LocalSpec{};
  choose_merge(s);
  return s;
}

// The NIFF 1.0 path: one 9-component track of the records (t, Euler angles, classical scale).
LocalSpec niff1_spec(const AnimGroup& g, reference::Niff1Source source) {
  LocalSpec s;
  switch (source) {
    case reference::Niff1Source::kStatic:
    case reference::Niff1Source::kFull:
      s.source = Source::kNiff1Hold;
      break;
    case reference::Niff1Source::kKey:
      s.source = Source::kNiff1Key;
      break;
    case reference::Niff1Source::kNone:
      return s;
  }
  s.group = &g;
  s.rotation = RotationKind::kEuler;
  s.euler_order = euler_order_of(g.rot_order);
  s.flags = kHasTranslation | kHasRotation | kHasClassicalScale;
  return s;
}

// A BILLBOARD_OBJ group's local transform is the identity: its aim frame is the node's special
// step.
LocalSpec local_spec(const AnimGroup* g) {
  const reference::LocalSources sources = reference::local_sources(g);
  switch (sources.path) {
    case reference::LocalPath::kChannels:
      return channel_spec(*g, sources);
    case reference::LocalPath::kNiff1:
      return niff1_spec(*g, sources.niff1);
    case reference::LocalPath::kBillboard:
    case reference::LocalPath::kIdentity:
      break;
  }
  return {};
}

// SEMANTICS §6: s_k is the Joint's UniqueScale when that channel feeds its transform and has
// more than one key.
LocalSpec joint_spec(const AnimGroup* g) {
  LocalSpec s;
  if (reference::local_sources(g).scale != reference::ScaleSource::kUnique ||
      g->channels->unique_scale.size() <= 1)
    return s;
  s.source = Source::kChannels;
  s.group = g;
  s.unique_scale = &g->channels->unique_scale;
  s.flags = kHasUniqueScale;
  return s;
}

// The effector's goal (own translation) and R_E; its scale is unused.
LocalSpec effector_spec(const AnimGroup* g) {
  LocalSpec s = local_spec(g);
  if (s.source != Source::kChannels) return s;
  s.flags &= static_cast<std::uint8_t>(~(kHasUniqueScale | kHasClassicalScale));
  s.unique_scale = s.classical_scale = nullptr;
  if (s.flags == 0) return LocalSpec{};
  s.merge = Merge::kNone;
  choose_merge(s);
  return s;
}

}  // namespace

LocalSpec node_spec(const SceneNode& node) {
  switch (node.ik) {
    case IkMode::kOrdinary:
      return node.billboard.enabled ? LocalSpec{} : local_spec(node.group);
    case IkMode::kJoint0:
    case IkMode::kJoint1:
      return joint_spec(node.group);
    case IkMode::kEffector:
      return effector_spec(node.group);
    case IkMode::kParentFrame:
    case IkMode::kRootFrame:
      break;
  }
  return {};
}

}  // namespace niff2::compiler
