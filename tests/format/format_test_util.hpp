// Helpers the validator tests share (validator_test.cpp, validate_structure_test.cpp,
// validate_animation_test.cpp, validate_links_test.cpp): a small model built in code, the base
// model, which the tests break one thing at a time; diagnostics as comparable values.
//
// The base model (NIFF 2.0, 1264 bytes), offsets worked out by hand (niff2-anim-format.md
// §2–§10; BaseModel.LayoutIsAsWorkedOut pins them):
//   0x000 FileHeader (136 bytes: 100 + the 36-byte NIFF 2.0 block)
//   0x088 SceneList (68): 44-byte header, scene_obj_link[0] = 0 at 0x0b4, 20-byte NEB at 0x0b8
//   0x0cc ObjList (268): header 32
//         0x0ec Obj[0] (120): name 0, anim 0, obj_child_link[0] = 1 at 0x144, NEB at 0x148
//         0x164 Obj[1] (116): name 1, parent 0 (0x1a0), anim 1 (0x1ac), NEB at 0x1bc
//   0x1d8 AnimList (616): header 32
//         0x1f8 AnimGroup[0] (260): NEB at 0x228 (use 0x22), keys at 0x2bc:
//               RotateX[0] 0x2bc (key 0), RotateX[1] 0x2cc (key 10), Translation[0] 0x2dc
//         0x2fc AnimGroup[1] (324): ANIM_TYPE_KEY, Anim[0] 0x32c (key 0 → 10),
//               Anim[1] 0x36c (key 10 → none), NEB at 0x3ac (use 0)
//   0x440 NameList (80): Name[0] "root" 0x460, Name[1] "leaf" 0x478
//   0x490 ChainRootList, 0x4a8 JointList, 0x4c0 EffectorList, 0x4d8 ExternalNameList (24 each)
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "niff2/io.hpp"
#include "niff2/validate.hpp"

namespace niff2::format_test {

inline constexpr auto E = Diagnostic::Severity::kError;
inline constexpr auto W = Diagnostic::Severity::kWarning;

struct D {
  Diagnostic::Severity severity;
  std::string code;
  std::size_t offset;
  std::string path;
  friend bool operator==(const D&, const D&) = default;
  friend bool operator<(const D& a, const D& b) {
    return std::tie(a.offset, a.code, a.path) < std::tie(b.offset, b.code, b.path);
  }
  friend std::ostream& operator<<(std::ostream& os, const D& d) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "0x%zx", d.offset);
    return os << (d.severity == E ? "error " : "warning ") << d.code << ' ' << buf << ' ' << d.path;
  }
};

inline std::vector<D> diags(const File& f) {
  std::vector<D> out;
  for (const Diagnostic& d : validate_file(f))
    out.push_back({d.severity, d.code, d.offset, d.path});
  std::sort(out.begin(), out.end());
  return out;
}

inline Name make_name(u32 index, std::string_view s) {
  Name n;
  n.index = index;
  n.set(s);
  return n;
}

inline AngleKey angle_key(u32 interpolation, u32 key, float value) {
  AngleKey k;
  k.interpolation = interpolation;
  k.key = key;
  k.value = {Float32(value)};
  return k;
}

inline AnimRecord key_record(u32 index, u32 key, u32 next_key) {
  AnimRecord r;
  r.tag = tag::kAnimKey;
  r.index = index;
  AnimKeyBody body;
  body.key = key;
  body.next_key = next_key;
  body.interpolation = interp1::kLinear;
  r.body = body;
  return r;
}

inline File base_model() {
  File f;
  f.header.version = 0x02000200;
  f.header.niff2_list_num_byte = std::array<u32, kNiff2ListCount>{};

  SceneList scene;
  scene.obj_links = {0};
  scene.niff2 = SceneNiff2{};

  ObjList objs;
  Obj o0;
  o0.name_index = 0;
  o0.anim_link = 0;
  o0.child_links = {1};
  o0.niff2 = ObjNiff2{};
  Obj o1;
  o1.name_index = 1;
  o1.parent_link = 0;
  o1.anim_link = 1;
  o1.niff2 = ObjNiff2{};
  objs.elements = {o0, o1};

  AnimList anims;
  AnimGroup g0;
  g0.name_index = 0;
  ChannelBlock c0;
  c0.use_animation_channel = channel_bit(Channel::kRotateX) | channel_bit(Channel::kTranslation);
  c0.rotate_x = {angle_key(interp::kHermite, 0, 0.f), angle_key(interp::kHermite, 10, 1.f)};
  Vec3Key t;
  t.value = {Float32(1.f), Float32(2.f), Float32(3.f)};
  c0.translation = {t};
  g0.channels = c0;
  AnimGroup g1;
  g1.name_index = 1;
  g1.anim_type = static_cast<u32>(AnimType::kKey);
  g1.records = {key_record(0, 0, 10), key_record(1, 10, kNone)};
  g1.channels = ChannelBlock{};
  anims.elements = {g0, g1};

  NameList names;
  names.elements = {make_name(0, "root"), make_name(1, "leaf")};

  ExternalNameList external;
  f.lists = {scene,           objs,        anims,          names,
             ChainRootList{}, JointList{}, EffectorList{}, std::move(external)};
  finalize_sizes(f);
  return f;
}

// Write and read back: the model then carries the offsets where each element was read.
inline File reread(const File& f) {
  const auto bytes = write_file(f);
  auto r = read_file(bytes);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? std::move(*r) : File{};
}

inline AnimGroup& group(File& f, std::size_t i) {
  return f.find<AnimList>()->elements[i];
}
inline Obj& obj(File& f, std::size_t i) {
  return f.find<ObjList>()->elements[i];
}
inline ChannelBlock& channels(File& f, std::size_t i) {
  return *group(f, i).channels;
}

inline OpaqueList opaque(u32 list_tag_word, std::vector<u32> words) {
  OpaqueList l;
  l.tag = list_tag_word;
  for (u32 w : words)
    for (int s = 24; s >= 0; s -= 8) l.bytes.push_back(static_cast<std::uint8_t>(w >> s));
  return l;
}

}  // namespace niff2::format_test
