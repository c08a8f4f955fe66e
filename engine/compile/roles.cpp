// Step 4 of compile: roles and their tracks (roles.hpp).
#include "compile/roles.hpp"

namespace niff2::compiler {

namespace {

constexpr TrackClass kRoleClass[kRoleCount] = {
    TrackClass::kVec3,   TrackClass::kVec3,   TrackClass::kVec3, TrackClass::kScalar,
    TrackClass::kScalar, TrackClass::kScalar, TrackClass::kVec3, TrackClass::kVec6,
    TrackClass::kVec9,   TrackClass::kVec9,   TrackClass::kAxis, TrackClass::kVec6,
    TrackClass::kVec9,   TrackClass::kHold9};

// The key frames of a track.
template <std::size_t N>
std::vector<u32> frames_of(const std::vector<Key<N>>& keys) {
  std::vector<u32> f;
  for (const auto& k : keys) f.push_back(k.key);
  return f;
}

}  // namespace

TrackClass role_class(Role r) {
  return kRoleClass[r];
}

std::uint8_t role_plane(Role r) {
  switch (r) {
    case kRoleTranslation:
    case kRoleTranslationEuler:
    case kRoleTranslationEulerUniqueScale:
    case kRoleTranslationEulerClassicalScale:
    case kRoleNiff1Key:
    case kRoleNiff1Hold:
      return kPlaneT;
    case kRoleUniqueScale:
    case kRoleClassicalScale:
      return kPlaneScale;
    case kRoleRotateX:
    case kRoleEuler:
      return kPlaneEuler;
    case kRoleRotateY:
      return kPlaneEuler + 1;
    case kRoleRotateZ:
      return kPlaneEuler + 2;
    case kRoleRotateAxis:
    case kRoleOrientationXY:
    default:
      return kPlaneAux;
  }
}

std::vector<Measure> role_measures(Role r) {
  constexpr Measure value = Measure::kValue, angle = Measure::kAngle,
                    direction = Measure::kDirection;
  switch (r) {
    case kRoleRotateX:
    case kRoleRotateY:
    case kRoleRotateZ:
      return {angle};
    case kRoleEuler:
      return {angle, angle, angle};
    case kRoleTranslationEuler:
      return {value, value, value, angle, angle, angle};
    case kRoleTranslationEulerUniqueScale:
    case kRoleTranslationEulerClassicalScale:
    case kRoleNiff1Key:
      return {value, value, value, angle, angle, angle, value, value, value};
    case kRoleRotateAxis:
      return {direction, direction, direction, angle};
    case kRoleOrientationXY:
      return {direction, direction, direction, direction, direction, direction};
    default:
      return {};  // translations and scales: kValue
  }
}

bool has_role(const LocalSpec& s, Role r) {
  if (s.source == Source::kNiff1Key) return r == kRoleNiff1Key;
  if (s.source == Source::kNiff1Hold) return r == kRoleNiff1Hold;
  if (s.source != Source::kChannels) return false;
  const bool full = s.merge == Merge::kTranslationEuler || s.merge == Merge::kTranslationEulerScale;
  switch (r) {
    case kRoleTranslation:
      return !full && (s.flags & kHasTranslation);
    case kRoleUniqueScale:
      return s.merge != Merge::kTranslationEulerScale && (s.flags & kHasUniqueScale);
    case kRoleClassicalScale:
      return s.merge != Merge::kTranslationEulerScale && (s.flags & kHasClassicalScale);
    case kRoleRotateX:
    case kRoleRotateY:
    case kRoleRotateZ:
      return s.rotation == RotationKind::kEuler && s.merge == Merge::kNone;
    case kRoleEuler:
      return s.merge == Merge::kEuler;
    case kRoleTranslationEuler:
      return s.merge == Merge::kTranslationEuler;
    case kRoleTranslationEulerUniqueScale:
      return s.merge == Merge::kTranslationEulerScale && (s.flags & kHasUniqueScale);
    case kRoleTranslationEulerClassicalScale:
      return s.merge == Merge::kTranslationEulerScale && (s.flags & kHasClassicalScale);
    case kRoleRotateAxis:
      return s.rotation == RotationKind::kAxis;
    case kRoleOrientationXY:
      return s.rotation == RotationKind::kOxy;
    default:
      return false;
  }
}

TrackKeys track_keys(const LocalSpec& s, Role r) {
  TrackKeys t;
  // The track's frames are its first key vector's (merged channels share them).
  bool first = true;
  for_each_key_vector(s, r, [&](const auto* keys, std::size_t) {
    if (keys && first) t.frames = frames_of(*keys), first = false;
  });
  for_each_key_vector(s, r, [&](const auto* keys, std::size_t) {
    if (keys)
      append_components(*keys, t.components);
    else
      append_zero(t.frames.size(), t.components);  // an absent Euler axis
  });
  return t;
}

namespace {

// Component c, c0 .. c0 + N − 1 of `components`, into the keys (track_keys's order).
template <std::size_t N>
void store_components(const std::vector<Component>& components, std::size_t c0,
                      std::vector<Key<N>>& keys) {
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (std::size_t c = 0; c < N; ++c) {
      keys[i].value[c] = static_cast<float>(components[c0 + c].value[i]);
      keys[i].differential[c] = static_cast<float>(components[c0 + c].diff[i]);
    }
}

}  // namespace

void store_track_keys(const std::vector<Component>& components, const LocalSpec& s, Role r,
                      LossyScene& lossy) {
  for_each_key_vector(s, r, [&](const auto* keys, std::size_t first) {
    if (keys) store_components(components, first, lossy.mutable_keys(keys));
  });
}

std::vector<const void*> track_key_vectors(const LocalSpec& s, Role r) {
  std::vector<const void*> out;
  for_each_key_vector(s, r, [&](const auto* keys, std::size_t) {
    if (keys) out.push_back(keys);
  });
  return out;
}

TrackRange write_track(const LocalSpec& s, Role r, RecordWriter& w) {
  if (r == kRoleNiff1Key) return w.add_niff1_key(*s.group);
  if (r == kRoleNiff1Hold) return w.add_niff1_hold(*s.group);
  const TrackKeys t = track_keys(s, r);
  return class_keys(w.track_class()) ? w.add_keys(t.frames, t.components)
                                     : w.add(t.frames, t.components);
}

bool keys_representable_track(const LocalSpec& s, Role r) {
  if (r == kRoleNiff1Key || r == kRoleNiff1Hold || r == kRoleRotateAxis) return false;
  if (r >= kRoleRotateX && r <= kRoleRotateZ && s.angle[r - kRoleRotateX] == nullptr)
    return true;  // the clip's constant 0 track
  const TrackKeys t = track_keys(s, r);
  return keys_representable(t.frames, t.components, role_measures(r));
}

}  // namespace niff2::compiler
