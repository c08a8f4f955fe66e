// The reader: bytes → File. Walks the lists by their own tags and sizes from
// file_header_num_byte (niff2-anim-format.md §2.2), decodes the lists the engine uses and keeps
// every other byte, so the writer can reproduce the input exactly.
//
// Placement follows the fixed layouts; descriptive words (element size words, header sizes,
// *_num_byte fields) are kept as read and judged by the validator, not here. The reader fails
// only when a structure cannot be placed: a size or count that runs past its enclosing block.

#include <algorithm>
#include <string>
#include <utility>

#include "format/byte_io.hpp"
#include "format/layout.hpp"
#include "niff2/io.hpp"

namespace niff2 {
namespace {

using format::Cursor;
using format::indexed;
using format::PathScope;
using format::PathStack;

std::vector<u32> read_words(Cursor& c, u32 count, const char* what) {
  c.need_records(count, 4, what);
  std::vector<u32> v(count);
  for (auto& w : v) w = c.u32_word();
  return v;
}

// Two parallel u32 arrays (file-name indices, then name indices) as ExternalRefs.
std::vector<ExternalRef> read_external_refs(Cursor& c, u32 count, const char* what) {
  c.need_records(count, 8, what);
  std::vector<ExternalRef> refs(count);
  for (auto& r : refs) r.file_name_index = c.u32_word();
  for (auto& r : refs) r.name_index = c.u32_word();
  return refs;
}

Vec3f read_vec3(Cursor& c) {
  return {c.f32(), c.f32(), c.f32()};
}

// ---- SceneList --------------------------------------------------------------------------------

SceneList read_scene(Cursor c) {
  SceneList s;
  s.offset = c.pos();
  c.need(44, "SceneList header");
  c.u32_word();  // tag
  s.header_size = c.u32_word();
  c.u32_word();  // scene_size: placed the list, derived on write
  s.cfg = c.u32_word();
  s.name_index = c.u32_word();
  const u32 n_obj = c.u32_word(), n_env = c.u32_word(), n_cam = c.u32_word(),
            n_light = c.u32_word();
  const u32 neb = c.u32_word(), ueb = c.u32_word();
  s.obj_links = read_words(c, n_obj, "scene_obj_link");
  s.env_links = read_words(c, n_env, "scene_env_link");
  s.cam_links = read_words(c, n_cam, "scene_cam_link");
  s.light_links = read_words(c, n_light, "scene_light_link");
  {
    PathScope scope(c.path(), "NintendoExtensionBlock");
    Cursor nb = c.take(neb, "SceneList NintendoExtensionBlock");
    if (neb >= 20) {
      SceneNiff2 x;
      const u32 n_cr = nb.u32_word(), e_obj = nb.u32_word(), e_env = nb.u32_word(),
                e_cam = nb.u32_word(), e_light = nb.u32_word();
      x.chain_root_links = read_words(nb, n_cr, "scene_chain_root_link_index");
      x.external_objs = read_external_refs(nb, e_obj, "external obj names");
      x.external_envs = read_external_refs(nb, e_env, "external env names");
      x.external_cams = read_external_refs(nb, e_cam, "external cam names");
      x.external_lights = read_external_refs(nb, e_light, "external light names");
      s.niff2 = std::move(x);
    }
    s.neb_extra = nb.rest();
  }
  s.ueb = c.take(ueb, "SceneList UserExtensionBlock").rest();
  s.tail = c.rest();
  return s;
}

// ---- Elements -------------------------------------------------------------------------------

Obj read_obj(Cursor c) {
  Obj o;
  o.offset = c.pos();
  c.need(0x58, "Obj header");
  o.tag = c.u32_word();
  o.index = c.u32_word();
  o.size_word = c.u32_word();
  o.name_index = c.u32_word();
  o.state = c.u32_word();
  o.type = c.u32_word();
  o.group = c.u32_word();
  o.pri = c.u32_word();
  o.render_cycle_type = c.u32_word();
  o.render_pri = c.u32_word();
  o.render_type0 = c.u32_word();
  o.render_type1 = c.u32_word();
  o.have_link_billboard = c.u32_word();
  const u32 n_lod = c.u32_word(), n_child = c.u32_word();
  o.parent_link = c.u32_word();
  o.shape_link = c.u32_word();
  o.mat_link = c.u32_word();
  o.anim_link = c.u32_word();
  o.coll_link = c.u32_word();
  const u32 neb = c.u32_word(), ueb = c.u32_word();
  c.need_records(n_lod, 8, "obj_lod_dist/obj_lod_link");
  o.lods.resize(n_lod);
  for (auto& l : o.lods) l.distance = c.f32();
  for (auto& l : o.lods) l.link = c.u32_word();
  o.child_links = read_words(c, n_child, "obj_child_link");
  {
    PathScope scope(c.path(), "NintendoExtensionBlock");
    Cursor nb = c.take(neb, "Obj NintendoExtensionBlock");
    if (neb >= 28) {
      ObjNiff2 x;
      x.render_cycle_type_for_fog = nb.u32_word();
      x.render_pri_for_fog = nb.u32_word();
      x.render_type0_for_fog = nb.u32_word();
      x.render_type1_for_fog = nb.u32_word();
      const u32 n_cr = nb.u32_word(), n_elod = nb.u32_word(), n_eobj = nb.u32_word();
      x.chain_root_links = read_words(nb, n_cr, "obj_chain_root_link");
      nb.need_records(n_elod, 12, "external_obj_lod arrays");
      x.external_lods.resize(n_elod);
      for (auto& l : x.external_lods) l.distance = nb.f32();
      for (auto& l : x.external_lods) l.ref.file_name_index = nb.u32_word();
      for (auto& l : x.external_lods) l.ref.name_index = nb.u32_word();
      x.external_objs = read_external_refs(nb, n_eobj, "external_obj arrays");
      o.niff2 = std::move(x);
    }
    o.neb_extra = nb.rest();
  }
  o.ueb = c.take(ueb, "Obj UserExtensionBlock").rest();
  o.tail = c.rest();
  return o;
}

AnimRecord read_anim_record(Cursor& group, std::size_t i) {
  PathScope scope(group.path(), indexed("Anim", i));
  group.need(format::kAnimRecordHeadBytes, "Anim record head");
  const std::size_t at = group.pos();
  const u32 size = group.peek_u32(at + 8);
  if (size < format::kAnimRecordHeadBytes || size % 4 != 0) {
    group.fail(read_error::kBadSize, at + 8,
               "anim_size " + std::to_string(size) + " is not a multiple of 4 of at least 12");
  }
  Cursor c = group.take(size, "Anim record");
  AnimRecord r;
  r.offset = at;
  r.tag = c.u32_word();
  r.index = c.u32_word();
  c.u32_word();  // anim_size: placed the record, derived on write
  auto transform = [&c] {
    AnimTransform t;
    t.translate = read_vec3(c);
    t.rotate = read_vec3(c);
    t.expand_flag = c.u32_word();
    t.scale = read_vec3(c);
    return t;
  };
  if ((r.tag == tag::kAnimStatic || r.tag == tag::kAnimFull) &&
      size >= format::kAnimTransformRecordBytes) {
    r.body = transform();
  } else if (r.tag == tag::kAnimKey && size >= format::kAnimKeyRecordBytes) {
    AnimKeyBody k;
    k.key = c.u32_word();
    k.next_key = c.u32_word();
    k.interpolation = c.u32_word();
    k.transform = transform();
    r.body = k;
  } else if (r.tag == tag::kAnimBillboardObj && size >= format::kAnimBillboardRecordBytes) {
    AnimBillboardBody b;
    b.lookat_obj = c.u32_word();
    b.upper_obj = c.u32_word();
    r.body = b;
  } else {
    r.body = AnimRawBody{c.rest()};
  }
  r.tail = c.rest();
  return r;
}

template <std::size_t N>
std::vector<Key<N>> read_keys(Cursor& c, u32 count) {
  c.need_records(count, 8 + 8 * N, "key array");
  std::vector<Key<N>> keys(count);
  for (auto& k : keys) {
    k.interpolation = c.u32_word();
    k.key = c.u32_word();
    for (auto& v : k.value) v = c.f32();
    for (auto& d : k.differential) d = c.f32();
  }
  return keys;
}

ChannelBlock read_channel_block(Cursor& nb) {
  ChannelBlock b;
  b.offset = nb.pos();
  b.use_animation_channel = nb.u32_word();
  std::array<u32, kChannelCount> counts{};
  for (auto& n : counts) n = nb.u32_word();
  for (auto& t : b.targets) {
    t.kind = nb.u32_word();
    t.index = nb.u32_word();
  }
  for (auto& e : b.external) {
    e.file_name_index = nb.u32_word();
    e.name_index = nb.u32_word();
  }
  std::uint64_t key_bytes = 0;
  for (int c = 0; c < kChannelCount; ++c)
    key_bytes += std::uint64_t{counts[c]} * channel_record_size(static_cast<Channel>(c));
  if (key_bytes > nb.remaining()) {
    nb.fail(read_error::kTruncated, nb.pos(),
            "key arrays need " + std::to_string(key_bytes) + " bytes, the block has " +
                std::to_string(nb.remaining()) + " after its 148-byte fixed part");
  }
  auto at = [&counts](Channel c) { return counts[static_cast<int>(c)]; };
  b.rotate_axis = read_keys<4>(nb, at(Channel::kRotateAxis));
  b.rotate_x = read_keys<1>(nb, at(Channel::kRotateX));
  b.rotate_y = read_keys<1>(nb, at(Channel::kRotateY));
  b.rotate_z = read_keys<1>(nb, at(Channel::kRotateZ));
  b.orientation_xy = read_keys<6>(nb, at(Channel::kOrientationXY));
  b.translation = read_keys<3>(nb, at(Channel::kTranslation));
  b.unique_scale = read_keys<3>(nb, at(Channel::kUniqueScale));
  b.classical_scale = read_keys<3>(nb, at(Channel::kClassicalScale));
  return b;
}

AnimGroup read_anim_group(Cursor c) {
  AnimGroup g;
  g.offset = c.pos();
  c.need(48, "AnimGroup header");
  g.tag = c.u32_word();
  g.index = c.u32_word();
  g.header_size = c.u32_word();
  g.size_word = c.u32_word();
  g.name_index = c.u32_word();
  g.anim_type = c.u32_word();
  g.frame_rate = c.u32_word();
  const u32 anim_num = c.u32_word();
  g.loop = c.u32_word();
  g.rot_order = c.u32_word();
  const u32 neb = c.u32_word(), ueb = c.u32_word();
  // Records start right after the 48-byte header whatever header_size says (SEMANTICS §8.25).
  c.need_records(anim_num, 12, "Anim records");
  g.records.reserve(anim_num);
  for (u32 i = 0; i < anim_num; ++i) g.records.push_back(read_anim_record(c, i));
  {
    PathScope scope(c.path(), "NintendoExtensionBlock");
    Cursor nb = c.take(neb, "AnimGroup NintendoExtensionBlock");
    if (neb >= 148) g.channels = read_channel_block(nb);
    g.neb_extra = nb.rest();
  }
  g.ueb = c.take(ueb, "AnimGroup UserExtensionBlock").rest();
  g.tail = c.rest();
  return g;
}

Name read_name(Cursor c) {
  Name n;
  n.offset = c.pos();
  c.need(16, "Name header");
  n.tag = c.u32_word();
  n.index = c.u32_word();
  n.header_size = c.u32_word();
  n.size_word = c.u32_word();
  n.text = c.rest();
  return n;
}

// The arrays and blocks ChainRoot, Joint and Effector share after their fixed words.
template <class Node>
void read_ik_arrays(Cursor& c, Node& node, u32 obj_num, u32 ext_num, u32 neb, u32 ueb) {
  node.obj_index = read_words(c, obj_num, "obj_index");
  node.external_objs = read_external_refs(c, ext_num, "external_obj arrays");
  node.neb = c.take(neb, "NintendoExtensionBlock").rest();
  node.ueb = c.take(ueb, "UserExtensionBlock").rest();
  node.tail = c.rest();
}

ChainRoot read_chain_root(Cursor c) {
  ChainRoot r;
  r.offset = c.pos();
  c.need(44, "ChainRoot header");
  r.tag = c.u32_word();
  r.index = c.u32_word();
  r.size_word = c.u32_word();
  r.name_index = c.u32_word();
  r.type = c.u32_word();
  const u32 obj_num = c.u32_word(), ext_num = c.u32_word();
  r.anim_index = c.u32_word();
  r.joint_index = c.u32_word();
  const u32 neb = c.u32_word(), ueb = c.u32_word();
  read_ik_arrays(c, r, obj_num, ext_num, neb, ueb);
  return r;
}

Joint read_joint(Cursor c) {
  Joint j;
  j.offset = c.pos();
  c.need(64, "Joint header");
  j.tag = c.u32_word();
  j.index = c.u32_word();
  j.size_word = c.u32_word();
  j.name_index = c.u32_word();
  j.joint_type = c.u32_word();
  j.length = c.f32();
  j.resplane_axis = read_vec3(c);
  const u32 obj_num = c.u32_word(), ext_num = c.u32_word();
  j.joint_index = c.u32_word();
  j.effector_index = c.u32_word();
  j.anim_index = c.u32_word();
  const u32 neb = c.u32_word(), ueb = c.u32_word();
  read_ik_arrays(c, j, obj_num, ext_num, neb, ueb);
  return j;
}

Effector read_effector(Cursor c) {
  Effector e;
  e.offset = c.pos();
  c.need(40, "Effector header");
  e.tag = c.u32_word();
  e.index = c.u32_word();
  e.size_word = c.u32_word();
  e.name_index = c.u32_word();
  e.type = c.u32_word();
  const u32 obj_num = c.u32_word(), ext_num = c.u32_word();
  e.anim_index = c.u32_word();
  const u32 neb = c.u32_word(), ueb = c.u32_word();
  read_ik_arrays(c, e, obj_num, ext_num, neb, ueb);
  return e;
}

// ---- Lists ----------------------------------------------------------------------------------

// A list with the common header of §2.3: count, size array, elements back to back, trailer.
// min_element_bytes: the fixed part of one element. A count is only trusted as far as the bytes
// after the size array could hold that many elements, so a count that fits the size array alone
// reserves no more than the input justifies.
template <class ListT, class ReadElement>
ListT read_element_list(Cursor c, std::string_view element_name, std::size_t min_element_bytes,
                        ReadElement read_element) {
  ListT list;
  list.frame.offset = c.pos();
  c.need(24, "list header");
  c.u32_word();  // tag
  list.frame.header_size = c.u32_word();
  c.u32_word();  // list_size: placed the list, derived on write
  const u32 count = c.u32_word();
  list.frame.neb_size = c.u32_word();
  list.frame.ueb_size = c.u32_word();
  const std::vector<u32> sizes = read_words(c, count, "element size array");
  list.elements.reserve(std::min<std::size_t>(count, c.remaining() / min_element_bytes));
  for (u32 i = 0; i < count; ++i) {
    PathScope scope(c.path(), indexed(element_name, i));
    if (sizes[i] % 4 != 0) {
      c.fail(read_error::kBadSize, list.frame.offset + 24 + 4 * std::size_t{i},
             "element size " + std::to_string(sizes[i]) + " is not a multiple of 4");
    }
    list.elements.push_back(read_element(c.take(sizes[i], "element")));
  }
  list.frame.trailer = c.rest();
  return list;
}

List read_list(std::span<const std::uint8_t> in, std::size_t begin, std::size_t end, u32 tag,
               bool decode, PathStack& path) {
  Cursor c(in, begin, end, path);
  if (decode) {
    switch (tag) {
      case tag::kSceneList:
        return read_scene(c);
      case tag::kObjList:
        return read_element_list<ObjList>(c, "Obj", 0x58, read_obj);
      case tag::kAnimList:
        return read_element_list<AnimList>(c, "AnimGroup", 48, read_anim_group);
      case tag::kNameList:
        return read_element_list<NameList>(c, "Name", 16, read_name);
      case tag::kChainRootList:
        return read_element_list<ChainRootList>(c, "ChainRoot", 44, read_chain_root);
      case tag::kJointList:
        return read_element_list<JointList>(c, "Joint", 64, read_joint);
      case tag::kEffectorList:
        return read_element_list<EffectorList>(c, "Effector", 40, read_effector);
      case tag::kExternalNameList:
        return read_element_list<ExternalNameList>(c, "ExternalName", 16, read_name);
      default:
        break;
    }
  }
  return OpaqueList{tag, c.rest(), begin};
}

bool is_decoded_tag(u32 t) {
  switch (t) {
    case tag::kSceneList:
    case tag::kObjList:
    case tag::kAnimList:
    case tag::kNameList:
    case tag::kChainRootList:
    case tag::kJointList:
    case tag::kEffectorList:
    case tag::kExternalNameList:
      return true;
    default:
      return false;
  }
}

File read_file_or_throw(std::span<const std::uint8_t> in, const ReadOptions& options) {
  PathStack path;
  Cursor all(in, 0, in.size(), path);
  if (in.size() > options.max_input_bytes) {
    all.fail(read_error::kTooLarge, 0,
             "input of " + std::to_string(in.size()) + " bytes exceeds the limit of " +
                 std::to_string(options.max_input_bytes));
  }
  File file;
  {
    PathScope scope(path, "FileHeader");
    all.need(16, "FileHeader");
    file.header.version = all.peek_u32(0);
    const u32 file_size = all.peek_u32(4);
    file.header.header_tag = all.peek_u32(8);
    const u32 header_bytes = all.peek_u32(12);
    if (file.header.header_tag != tag::kFileHeader) {
      all.fail(read_error::kNotNiff, 8, "header_tag is not TAG_HEADER (0): not a NIFF file");
    }
    if (file_size != in.size()) {
      all.fail(read_error::kFileSizeMismatch, 4,
               "file_size says " + std::to_string(file_size) + " bytes, the input has " +
                   std::to_string(in.size()));
    }
    if (header_bytes < 100 || header_bytes % 4 != 0) {
      all.fail(read_error::kBadSize, 12,
               "file_header_num_byte " + std::to_string(header_bytes) +
                   " is not a multiple of 4 of at least 100");
    }
    Cursor h = all.take(header_bytes, "FileHeader");
    for (int i = 0; i < 4; ++i) h.u32_word();  // read above
    for (auto& n : file.header.list_num_byte) n = h.u32_word();
    const u32 neb = h.u32_word(), ueb = h.u32_word();
    {
      PathScope nscope(path, "NintendoExtensionBlock");
      Cursor nb = h.take(neb, "FileHeader NintendoExtensionBlock");
      if (neb >= 36) {
        std::array<u32, kNiff2ListCount> w{};
        for (auto& x : w) x = nb.u32_word();
        file.header.niff2_list_num_byte = w;
      }
      file.header.neb_extra = nb.rest();
    }
    file.header.ueb = h.take(ueb, "FileHeader UserExtensionBlock").rest();
    file.header.tail = h.rest();
  }

  // Only the first list of each decoded kind is decoded; a repeat stays opaque (the validator
  // reports it as duplicate-list).
  std::vector<u32> decoded_tags;
  while (all.remaining() > 0) {
    const std::size_t at = all.pos();
    // Named before the head is checked, so a cut head has a path too (its tag when it has one).
    PathScope scope(path, all.remaining() >= 4 ? list_name(all.peek_u32(at)) : "List");
    all.need(12, "list head (tag, header size, list size)");
    const u32 t = all.peek_u32(at);
    const u32 size = all.peek_u32(at + 8);
    if (size < 12 || size % 4 != 0) {
      all.fail(read_error::kBadSize, at + 8,
               "list size " + std::to_string(size) + " is not a multiple of 4 of at least 12");
    }
    all.need(size, "list");
    const bool decode = is_decoded_tag(t) && std::find(decoded_tags.begin(), decoded_tags.end(),
                                                       t) == decoded_tags.end();
    if (decode) decoded_tags.push_back(t);
    file.lists.push_back(read_list(in, at, at + size, t, decode, path));
    all.take(size, "list");
  }
  return file;
}

}  // namespace

Result<File> read_file(std::span<const std::uint8_t> bytes, const ReadOptions& options) {
  try {
    return read_file_or_throw(bytes, options);
  } catch (const format::ReadFailure& f) {
    return f.error;
  } catch (const std::bad_alloc&) {
    return ReadError{Diagnostic::Severity::kError, std::string(read_error::kTooLarge), 0, 0, "",
                     "out of memory while reading"};
  }
}

}  // namespace niff2
