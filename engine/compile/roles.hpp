// Step 4 of compile: the roles a track plays for a slot, and each role's track.
//
// Invariant: for every slot, the tracks of the roles has_role grants write each input plane the
// slot's LocalFlags name exactly once (a merged track in place of the single-channel tracks it
// merges), so the kernels read every input they need and nothing else.
#pragma once

#include <cstdint>
#include <vector>

#include "compile/clip_data.hpp"
#include "compile/local_spec.hpp"
#include "compile/record_writer.hpp"
#include "compile/segment_conditioning.hpp"
#include "compile/world_error.hpp"

namespace niff2::compiler {

enum Role : int {
  kRoleTranslation,
  kRoleUniqueScale,
  kRoleClassicalScale,
  kRoleRotateX,
  kRoleRotateY,
  kRoleRotateZ,
  kRoleEuler,                           // Merge::kEuler
  kRoleTranslationEuler,                // Merge::kTranslationEuler
  kRoleTranslationEulerUniqueScale,     // Merge::kTranslationEulerScale with a UniqueScale
  kRoleTranslationEulerClassicalScale,  // Merge::kTranslationEulerScale with a ClassicalScale
  kRoleRotateAxis,
  kRoleOrientationXY,
  kRoleNiff1Key,
  kRoleNiff1Hold,
  kRoleCount
};

// The class of a role's track.
TrackClass role_class(Role r);
// The first input plane a role's track writes (clip_data.hpp, InputPlane).
std::uint8_t role_plane(Role r);
// How each component of a role's track is judged when the writer splits segments.
std::vector<Measure> role_measures(Role r);
// Whether a node with spec s needs a track of role r.
bool has_role(const LocalSpec& s, Role r);
// The track of role r for a node with spec s (has_role(s, r); for RotateX/Y/Z the axis is
// present) written by w: as key records when w writes a key class (keys_representable_track
// said yes), else as cubic (or hold) records.
TrackRange write_track(const LocalSpec& s, Role r, RecordWriter& w);
// The frames and per-component keys of a NIFF 2.0 channel role's track (not NIFF 1.0's): what
// write_track writes, component by component in the track's order.
struct TrackKeys {
  std::vector<u32> frames;
  std::vector<Component> components;
};
TrackKeys track_keys(const LocalSpec& s, Role r);
// The key vectors of a NIFF 2.0 channel role's track in track_keys's order: fn(keys, first)
// for each, `first` its first component in the track (keys nullptr for an absent Euler axis,
// which is one constant 0 component).
template <class Fn>
void for_each_key_vector(const LocalSpec& s, Role r, Fn&& fn) {
  std::size_t at = 0;
  auto visit = [&]<std::size_t N>(const std::vector<Key<N>>* keys) {
    fn(keys, at);
    at += N;
  };
  switch (r) {
    case kRoleTranslation:
      visit(s.translation);
      break;
    case kRoleUniqueScale:
      visit(s.unique_scale);
      break;
    case kRoleClassicalScale:
      visit(s.classical_scale);
      break;
    case kRoleRotateX:
    case kRoleRotateY:
    case kRoleRotateZ:
      visit(s.angle[r - kRoleRotateX]);
      break;
    case kRoleEuler:
      for (const auto* a : s.angle) visit(a);
      break;
    case kRoleTranslationEuler:
    case kRoleTranslationEulerUniqueScale:
    case kRoleTranslationEulerClassicalScale:
      visit(s.translation);
      for (const auto* a : s.angle) visit(a);
      if (r == kRoleTranslationEulerUniqueScale) visit(s.unique_scale);
      if (r == kRoleTranslationEulerClassicalScale) visit(s.classical_scale);
      break;
    case kRoleRotateAxis:
      visit(s.rotate_axis);
      break;
    case kRoleOrientationXY:
      visit(s.orientation_xy);
      break;
    default:
      break;  // NIFF 1.0: no key vectors
  }
}
// The reverse of track_keys, into a lossy copy of the scene: components (track_keys's order, of
// the spec s of lossy's node) become the values and differentials of s's key vectors, each
// rounded to float.
void store_track_keys(const std::vector<Component>& components, const LocalSpec& s, Role r,
                      LossyScene& lossy);
// The key vectors (their addresses) a role's track reads: tracks of two roles may share some
// (an AnimGroup on an ordinary node and on an IK node, whose spec drops a channel).
std::vector<const void*> track_key_vectors(const LocalSpec& s, Role r);
// Whether that track can be stored as key records (record_writer.hpp keys_representable): a
// NIFF 2.0 channel track other than RotateAxis's (whose records hold key i's axis, §8.4).
bool keys_representable_track(const LocalSpec& s, Role r);

}  // namespace niff2::compiler
