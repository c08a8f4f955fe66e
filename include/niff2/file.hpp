// The NIFF file model: what the bytes say, nothing more.
//
// Every field the reader decodes is here; everything it does not decode (opaque lists, unknown
// extension bytes, slack inside a declared size) is kept as bytes, so write(read(b)) == b.
// Layout reference: shared/spec/niff2-anim-format.md. Section numbers below refer to it.
//
// Which size words are stored and which are derived:
//  * Words that place data (counts, NEB/UEB sizes, list sizes, element sizes in a list's size
//    array, anim_size, file_size, file_header_num_byte) are derived by the writer from the
//    vectors and byte blocks below; the reader turns any slack they declare into `tail` bytes.
//  * Words that only describe (an element's own size word, header-size words, the FileHeader's
//    *_num_byte fields, tags, this_*_index) are kept exactly as read; the validator checks them
//    and finalize_sizes() recomputes them for a model built in code.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

using u32 = std::uint32_t;
using Bytes = std::vector<std::uint8_t>;

// "No link / not used" in every index field (§1).
inline constexpr u32 kNone = 0xffffffffu;

// An IEEE single stored by its bit pattern, so -0.0 and NaN payloads survive a round trip and
// models compare bit for bit. Converts implicitly to and from float.
struct NIFF2_API Float32 {
  u32 bits = 0;
  constexpr Float32() = default;
  constexpr Float32(float f) : bits(std::bit_cast<u32>(f)) {}  // NOLINT: implicit by design
  constexpr operator float() const { return std::bit_cast<float>(bits); }
  static constexpr Float32 from_bits(u32 b) {
    Float32 f;
    f.bits = b;
    return f;
  }
  friend constexpr bool operator==(Float32 a, Float32 b) { return a.bits == b.bits; }
};
using Vec3f = std::array<Float32, 3>;

// ---------------------------------------------------------------------------------------------
// Tags (§2.2) and flags.
namespace tag {
inline constexpr u32 kFileHeader = 0x00000000;
inline constexpr u32 kSceneList = 0x00010000;
inline constexpr u32 kEnvList = 0x00100000;
inline constexpr u32 kCamList = 0x000e0000;
inline constexpr u32 kLightList = 0x000f0000;
inline constexpr u32 kObjList = 0x00020000;
inline constexpr u32 kObj = 0x00020100;
inline constexpr u32 kShapeList = 0x00030000;
inline constexpr u32 kVtxList = 0x00040000;
inline constexpr u32 kTriList = 0x00080000;
inline constexpr u32 kColorList = 0x00050000;
inline constexpr u32 kVectorList = 0x00060000;
inline constexpr u32 kStList = 0x00070000;
inline constexpr u32 kPartList = 0x00090000;
inline constexpr u32 kMatList = 0x000a0000;
inline constexpr u32 kTexList = 0x000b0000;
inline constexpr u32 kTexImgList = 0x00120000;
inline constexpr u32 kAnimList = 0x000c0000;
inline constexpr u32 kAnimGroup = 0x000c0100;
inline constexpr u32 kAnimStatic = 0x000c0101;
inline constexpr u32 kAnimFrame = 0x000c0102;  // named in the spec, no layout (§5.4)
inline constexpr u32 kAnimFull = 0x000c0103;
inline constexpr u32 kAnimKey = 0x000c0104;
inline constexpr u32 kAnimBillboardObj = 0x000c0105;
inline constexpr u32 kCollList = 0x000d0000;
inline constexpr u32 kSwitchList = 0x00130000;
inline constexpr u32 kNameList = 0x00110000;
inline constexpr u32 kName = 0x00110100;
inline constexpr u32 kCiImgList = 0x00200000;
inline constexpr u32 kColorPaletteList = 0x00210000;
inline constexpr u32 kEnvelopeList = 0x00220000;
inline constexpr u32 kClusterList = 0x00280000;
inline constexpr u32 kWeightList = 0x00230000;
inline constexpr u32 kChainRootList = 0x00240000;
inline constexpr u32 kChainRoot = 0x00240100;
inline constexpr u32 kJointList = 0x00250000;
inline constexpr u32 kJoint = 0x00250100;
inline constexpr u32 kEffectorList = 0x00260000;
inline constexpr u32 kEffector = 0x00260100;
inline constexpr u32 kExternalNameList = 0x00270000;
inline constexpr u32 kExternalName = 0x00270100;
}  // namespace tag

// The lists a NIFF file holds, in the order of the FileHeader's *_num_byte fields.
// kNiff1ListCount fields in the base header, kNiff2ListCount in the NIFF2 block.
inline constexpr std::size_t kNiff1ListCount = 19;
inline constexpr std::size_t kNiff2ListCount = 9;
inline constexpr std::size_t kListCount = kNiff1ListCount + kNiff2ListCount;
// List tags indexed like FileHeader::list_num_byte (NIFF1 part then NIFF2 part).
NIFF2_API extern const std::array<u32, kListCount> kListTagByHeaderField;
// Tags in physical file order (§2.2); TriList comes after VtxList.
NIFF2_API extern const std::array<u32, kListCount> kListTagPhysicalOrder;
// "SceneList", "ObjList", ... for a list tag; "List(0x........)" for an unknown one.
NIFF2_API std::string list_name(u32 list_tag);
// Index into FileHeader::list_num_byte for a list tag, or -1.
NIFF2_API int header_field_of_list(u32 list_tag);

enum class AnimType : u32 { kStatic = 0, kFull = 2, kKey = 3, kBillboardObj = 4 };

// anim_rot_mtx_order values (§4.5).
namespace rot_order {
inline constexpr u32 kXYZ = 0x00010203;
inline constexpr u32 kXZY = 0x00010302;
inline constexpr u32 kYXZ = 0x00020103;
inline constexpr u32 kYZX = 0x00030102;
inline constexpr u32 kZXY = 0x00020301;
inline constexpr u32 kZYX = 0x00030201;
}  // namespace rot_order
// One of the six orders above (evaluation-rules.md §2: any other word is evaluated as XYZ).
NIFF2_API bool is_rotation_order(u32 word);

// NIFF 2.0 interpolation types (§7.1).
namespace interp {
inline constexpr u32 kConst = 0, kFull = 1, kLinear = 2, kHermite = 3;
}
// NIFF 1.0 KEY record interpolation types (§5.2).
namespace interp1 {
inline constexpr u32 kStatic = 0, kLinear = 1, kSlowIn = 2, kSlowOut = 4, kSlow = 6;
}

// Keyed channels, in key-array order (§6.5); bit i of use_animation_channel.
enum class Channel : int {
  kRotateAxis = 0,
  kRotateX,
  kRotateY,
  kRotateZ,
  kOrientationXY,
  kTranslation,
  kUniqueScale,
  kClassicalScale,
};
inline constexpr int kChannelCount = 8;
inline constexpr u32 channel_bit(Channel c) {
  return 1u << static_cast<int>(c);
}
NIFF2_API std::string_view channel_name(Channel c);  // "RotateAxis", "RotateX", ...
// channel_name's inverse: "RotateAxis", ..., "ClassicalScale" → Channel; nullopt otherwise.
NIFF2_API std::optional<Channel> channel_from_name(std::string_view name);
NIFF2_API std::size_t channel_record_size(Channel c);  // 40, 16, 16, 16, 56, 32, 32, 32

// Constraint slots, in slot order (§6.1); bit 8 + slot of use_animation_channel.
enum class Constraint : int {
  kOrientation = 0,
  kDirection,
  kUpVector,
  kPreferredAxis,
  kPosition,
  kUniqueScale,
  kClassicalScale,
};
inline constexpr int kConstraintCount = 7;
inline constexpr u32 constraint_bit(Constraint c) {
  return 1u << (8 + static_cast<int>(c));
}
NIFF2_API std::string_view constraint_name(Constraint c);  // "OrientationConstraint", ...

// ---------------------------------------------------------------------------------------------
// Small shared pieces.

// A (file name, Obj name) pair of ExternalNameList indices.
struct NIFF2_API ExternalRef {
  u32 file_name_index = kNone;
  u32 name_index = kNone;
  friend bool operator==(const ExternalRef&, const ExternalRef&) = default;
};

// ---------------------------------------------------------------------------------------------
// FileHeader (§2.1).

// The version word's NIFF version (bits 15..0) is one this library implements: 1.00 (0x0100) or
// 2.00 (0x0200). Maker and tool codes (bits 31..16) are free. Files of other versions are read
// with the NIFF 1.0 layout (2.xx: NIFF 2.0) and validate_file warns (unknown-version).
NIFF2_API bool is_known_version(u32 version);

struct NIFF2_API FileHeader {
  u32 version = 0x02000200;  // maker 0x02, tool 0x00, NIFF 2.00
  u32 header_tag = tag::kFileHeader;
  // *_list_num_byte as written; kept, not trusted: the reader walks the lists by their own sizes.
  std::array<u32, kNiff1ListCount> list_num_byte{};
  // The NIFF2 NintendoExtensionBlock, when its size is at least 36 bytes.
  std::optional<std::array<u32, kNiff2ListCount>> niff2_list_num_byte;
  Bytes neb_extra;  // NEB bytes after the nine words (or the whole NEB when it is shorter)
  Bytes ueb;        // UserExtensionBlock
  Bytes tail;       // bytes up to file_header_num_byte beyond the blocks

  bool is_niff2() const { return ((version >> 8) & 0xff) == 0x02; }
  friend bool operator==(const FileHeader&, const FileHeader&) = default;
};

// ---------------------------------------------------------------------------------------------
// A list whose contents the reader does not decode: the whole list, header included.
struct NIFF2_API OpaqueList {
  u32 tag = 0;
  Bytes bytes;
  std::size_t offset = 0;  // where it was read (not written)
  friend bool operator==(const OpaqueList&, const OpaqueList&) = default;
};

// The part every element list (§2.3) shares. Count, list size and the element size array are
// derived from the elements; the header size and the list-level block size words are kept.
struct NIFF2_API ListFrame {
  u32 header_size = 0;  // as read (24 + 4·count in every sample)
  u32 neb_size = 0;     // list-level NintendoExtensionBlock size word
  u32 ueb_size = 0;     // list-level UserExtensionBlock size word
  Bytes trailer;        // bytes after the last element (the list-level NEB and UEB)
  std::size_t offset = 0;
  friend bool operator==(const ListFrame&, const ListFrame&) = default;
};

// ---------------------------------------------------------------------------------------------
// SceneList (§9.2).
struct NIFF2_API SceneNiff2 {
  std::vector<u32> chain_root_links;
  std::vector<ExternalRef> external_objs, external_envs, external_cams, external_lights;
  friend bool operator==(const SceneNiff2&, const SceneNiff2&) = default;
};
struct NIFF2_API SceneList {
  u32 header_size = 44;
  u32 cfg = 0;
  u32 name_index = kNone;
  std::vector<u32> obj_links, env_links, cam_links, light_links;
  std::optional<SceneNiff2> niff2;  // NEB of at least 20 bytes
  Bytes neb_extra, ueb, tail;
  std::size_t offset = 0;
  friend bool operator==(const SceneList&, const SceneList&) = default;
};

// ---------------------------------------------------------------------------------------------
// ObjList / Obj (§9.1).
struct NIFF2_API ObjLod {
  Float32 distance;
  u32 link = kNone;
  friend bool operator==(const ObjLod&, const ObjLod&) = default;
};
struct NIFF2_API ExternalLod {
  Float32 distance;
  ExternalRef ref;
  friend bool operator==(const ExternalLod&, const ExternalLod&) = default;
};
struct NIFF2_API ObjNiff2 {
  u32 render_cycle_type_for_fog = 0, render_pri_for_fog = 0;
  u32 render_type0_for_fog = 0, render_type1_for_fog = 0;
  std::vector<u32> chain_root_links;
  std::vector<ExternalLod> external_lods;
  std::vector<ExternalRef> external_objs;
  friend bool operator==(const ObjNiff2&, const ObjNiff2&) = default;
};
struct NIFF2_API Obj {
  u32 tag = tag::kObj;
  u32 index = 0;      // this_obj_index
  u32 size_word = 0;  // obj_size as read
  u32 name_index = kNone;
  u32 state = 1, type = 0, group = 0, pri = 0;
  u32 render_cycle_type = 0, render_pri = 0, render_type0 = 0, render_type1 = 0;
  u32 have_link_billboard = 0;
  u32 parent_link = kNone, shape_link = kNone, mat_link = kNone, anim_link = kNone;
  u32 coll_link = kNone;
  std::vector<ObjLod> lods;
  std::vector<u32> child_links;
  std::optional<ObjNiff2> niff2;  // NEB of at least 28 bytes
  Bytes neb_extra, ueb, tail;
  std::size_t offset = 0;
  friend bool operator==(const Obj&, const Obj&) = default;
};

// ---------------------------------------------------------------------------------------------
// AnimList / AnimGroup / Anim (§3–§7).

// STATIC and FULL records (52 bytes) and the transform part of KEY records.
struct NIFF2_API AnimTransform {
  Vec3f translate{};
  Vec3f rotate{};  // Euler angles, radians
  u32 expand_flag = 0;
  Vec3f scale{Float32(1.f), Float32(1.f), Float32(1.f)};
  friend bool operator==(const AnimTransform&, const AnimTransform&) = default;
};
struct NIFF2_API AnimKeyBody {
  u32 key = 0;
  u32 next_key = kNone;
  u32 interpolation = interp1::kLinear;
  AnimTransform transform;
  friend bool operator==(const AnimKeyBody&, const AnimKeyBody&) = default;
};
struct NIFF2_API AnimBillboardBody {
  u32 lookat_obj = kNone;
  u32 upper_obj = kNone;
  friend bool operator==(const AnimBillboardBody&, const AnimBillboardBody&) = default;
};
// The bytes after the 12-byte head of a record whose tag has no layout (or is too short for it).
struct NIFF2_API AnimRawBody {
  Bytes bytes;
  friend bool operator==(const AnimRawBody&, const AnimRawBody&) = default;
};
struct NIFF2_API AnimRecord {
  u32 tag = tag::kAnimStatic;
  u32 index = 0;  // this_anim_index
  std::variant<AnimTransform, AnimKeyBody, AnimBillboardBody, AnimRawBody> body;
  Bytes tail;  // bytes beyond the layout, up to anim_size
  std::size_t offset = 0;
  friend bool operator==(const AnimRecord&, const AnimRecord&) = default;
};

// A NIFF 2.0 key with N floats and N differentials (§7.3).
template <std::size_t N>
struct Key {
  u32 interpolation = interp::kConst;
  u32 key = 0;
  std::array<Float32, N> value{};
  std::array<Float32, N> differential{};
  friend bool operator==(const Key&, const Key&) = default;
};
using RotateAxisKey = Key<4>;     // axis x, y, z, angle
using AngleKey = Key<1>;          // RotateX / RotateY / RotateZ
using OrientationXYKey = Key<6>;  // X axis x, y, z, Y axis x, y, z
using Vec3Key = Key<3>;           // Translation, UniqueScale, ClassicalScale

struct NIFF2_API ConstraintTarget {
  u32 kind = kNone;  // TAG_OBJ_LIST, TAG_CHAIN_ROOT_LIST, TAG_JOINT_LIST, TAG_EFFECTOR_LIST
  u32 index = kNone;
  friend bool operator==(const ConstraintTarget&, const ConstraintTarget&) = default;
};

// The NIFF2 channel block in an AnimGroup's NintendoExtensionBlock (§6).
struct NIFF2_API ChannelBlock {
  u32 use_animation_channel = 0;
  std::vector<RotateAxisKey> rotate_axis;
  std::vector<AngleKey> rotate_x, rotate_y, rotate_z;
  std::vector<OrientationXYKey> orientation_xy;
  std::vector<Vec3Key> translation, unique_scale, classical_scale;
  std::array<ConstraintTarget, kConstraintCount> targets{};
  std::array<ExternalRef, kConstraintCount> external{};

  std::size_t key_count(Channel c) const;
  std::size_t offset = 0;  // of the NEB start (not written)
  friend bool operator==(const ChannelBlock&, const ChannelBlock&) = default;
};

struct NIFF2_API AnimGroup {
  u32 tag = tag::kAnimGroup;
  u32 index = 0;         // this_anim_group_index
  u32 header_size = 48;  // as read: 48, or 196 from one Blender exporter (§8.25)
  u32 size_word = 0;     // anim_group_size as read
  u32 name_index = kNone;
  u32 anim_type = 0;  // AnimType
  u32 frame_rate = 1;
  u32 loop = 0;  // 0 = endless
  u32 rot_order = rot_order::kXYZ;
  std::vector<AnimRecord> records;
  std::optional<ChannelBlock> channels;  // NEB of at least 148 bytes
  Bytes neb_extra;  // NEB bytes after the key arrays (or the whole NEB when it is shorter)
  Bytes ueb, tail;
  std::size_t offset = 0;
  friend bool operator==(const AnimGroup&, const AnimGroup&) = default;
};

// ---------------------------------------------------------------------------------------------
// NameList and ExternalNameList elements (§10).
struct NIFF2_API Name {
  u32 tag = tag::kName;
  u32 index = 0;
  u32 header_size = 16;
  u32 size_word = 0;  // name_size as read
  Bytes text;         // the bytes after the 16-byte head, NUL padding included
  std::size_t offset = 0;
  // The string: text up to the first NUL.
  std::string str() const;
  // Replace the text with s, NUL-padded to a multiple of 4 with at least one NUL (Nintendo's
  // NIFF2 exporter policy).
  void set(std::string_view s);
  friend bool operator==(const Name&, const Name&) = default;
};

// ---------------------------------------------------------------------------------------------
// IK nodes (§9.3–9.5).
struct NIFF2_API ChainRoot {
  u32 tag = tag::kChainRoot;
  u32 index = 0;
  u32 size_word = 0;
  u32 name_index = kNone;
  u32 type = 0;
  u32 anim_index = kNone;
  u32 joint_index = kNone;
  std::vector<u32> obj_index;
  std::vector<ExternalRef> external_objs;
  Bytes neb, ueb, tail;
  std::size_t offset = 0;
  friend bool operator==(const ChainRoot&, const ChainRoot&) = default;
};

inline constexpr u32 kJointSecond = 0x00000001;
inline constexpr u32 kJointDown = 0x00010000;

struct NIFF2_API Joint {
  u32 tag = tag::kJoint;
  u32 index = 0;
  u32 size_word = 0;
  u32 name_index = kNone;
  u32 joint_type = 0;
  Float32 length;
  Vec3f resplane_axis{Float32(0.f), Float32(0.f), Float32(1.f)};
  u32 joint_index = kNone;     // next Joint
  u32 effector_index = kNone;  // Effector (last joint)
  u32 anim_index = kNone;
  std::vector<u32> obj_index;
  std::vector<ExternalRef> external_objs;
  Bytes neb, ueb, tail;
  std::size_t offset = 0;
  friend bool operator==(const Joint&, const Joint&) = default;
};

struct NIFF2_API Effector {
  u32 tag = tag::kEffector;
  u32 index = 0;
  u32 size_word = 0;
  u32 name_index = kNone;
  u32 type = 0;
  u32 anim_index = kNone;
  std::vector<u32> obj_index;
  std::vector<ExternalRef> external_objs;
  Bytes neb, ueb, tail;
  std::size_t offset = 0;
  friend bool operator==(const Effector&, const Effector&) = default;
};

// ---------------------------------------------------------------------------------------------
// Element lists and the file.
template <class Element>
struct ElementList {
  ListFrame frame;
  std::vector<Element> elements;
  friend bool operator==(const ElementList&, const ElementList&) = default;
};
using ObjList = ElementList<Obj>;
using AnimList = ElementList<AnimGroup>;
using NameList = ElementList<Name>;
using ChainRootList = ElementList<ChainRoot>;
using JointList = ElementList<Joint>;
using EffectorList = ElementList<Effector>;
struct NIFF2_API ExternalNameList : ElementList<Name> {
  friend bool operator==(const ExternalNameList&, const ExternalNameList&) = default;
};

// One list of the file. The first list with a decoded tag is decoded; a repeated one is opaque.
using List = std::variant<OpaqueList, SceneList, ObjList, AnimList, NameList, ChainRootList,
                          JointList, EffectorList, ExternalNameList>;
NIFF2_API u32 list_tag(const List& list);

struct NIFF2_API File {
  FileHeader header;
  std::vector<List> lists;  // in physical order, as read (or as built)

  // The decoded lists, or nullptr when the file has none.
  const SceneList* scene() const { return find<SceneList>(); }
  const ObjList* objs() const { return find<ObjList>(); }
  const AnimList* anims() const { return find<AnimList>(); }
  const NameList* names() const { return find<NameList>(); }
  const ChainRootList* chain_roots() const { return find<ChainRootList>(); }
  const JointList* joints() const { return find<JointList>(); }
  const EffectorList* effectors() const { return find<EffectorList>(); }
  const ExternalNameList* external_names() const { return find<ExternalNameList>(); }

  template <class L>
  const L* find() const {
    for (const auto& l : lists)
      if (const auto* p = std::get_if<L>(&l)) return p;
    return nullptr;
  }
  template <class L>
  L* find() {
    for (auto& l : lists)
      if (auto* p = std::get_if<L>(&l)) return p;
    return nullptr;
  }

  friend bool operator==(const File&, const File&) = default;
};

// Convenience for code that reads optional lists.
template <class E>
inline std::size_t count(const ElementList<E>* list) {
  return list ? list->elements.size() : 0;
}

}  // namespace niff2
