// The writer: File → bytes. Placement words (counts, block sizes, list and element sizes) are
// derived from the model by the layout sizes (layout.hpp, which the validator judges files by);
// descriptive words are written as stored (see file.hpp). So for a model the reader produced
// the output is the input, and for a model built in code one call to finalize_sizes() makes
// every descriptive word agree with the layout.

#include <algorithm>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "format/byte_io.hpp"
#include "format/layout.hpp"
#include "niff2/io.hpp"

namespace niff2 {
namespace {

using format::ByteWriter;
using format::element_bytes;

void write_vec3(ByteWriter& w, const Vec3f& v) {
  for (Float32 f : v) w.f32(f);
}

void write_words(ByteWriter& w, const std::vector<u32>& v) {
  for (u32 x : v) w.u32_word(x);
}

void write_external_refs(ByteWriter& w, const std::vector<ExternalRef>& refs) {
  for (const auto& r : refs) w.u32_word(r.file_name_index);
  for (const auto& r : refs) w.u32_word(r.name_index);
}

// ---- SceneList ------------------------------------------------------------------------------

Bytes scene_neb(const SceneList& s) {
  ByteWriter w;
  if (s.niff2) {
    const SceneNiff2& x = *s.niff2;
    w.size_word(x.chain_root_links.size());
    w.size_word(x.external_objs.size());
    w.size_word(x.external_envs.size());
    w.size_word(x.external_cams.size());
    w.size_word(x.external_lights.size());
    write_words(w, x.chain_root_links);
    write_external_refs(w, x.external_objs);
    write_external_refs(w, x.external_envs);
    write_external_refs(w, x.external_cams);
    write_external_refs(w, x.external_lights);
  }
  w.bytes(s.neb_extra);
  return std::move(w.data());
}

void write_scene(ByteWriter& w, const SceneList& s) {
  const Bytes neb = scene_neb(s);
  w.u32_word(tag::kSceneList);
  w.u32_word(s.header_size);
  w.size_word(format::scene_list_bytes(s));
  w.u32_word(s.cfg);
  w.u32_word(s.name_index);
  w.size_word(s.obj_links.size());
  w.size_word(s.env_links.size());
  w.size_word(s.cam_links.size());
  w.size_word(s.light_links.size());
  w.size_word(neb.size());
  w.size_word(s.ueb.size());
  write_words(w, s.obj_links);
  write_words(w, s.env_links);
  write_words(w, s.cam_links);
  write_words(w, s.light_links);
  w.bytes(neb);
  w.bytes(s.ueb);
  w.bytes(s.tail);
}

// ---- Elements -------------------------------------------------------------------------------

Bytes obj_neb(const Obj& o) {
  ByteWriter w;
  if (o.niff2) {
    const ObjNiff2& x = *o.niff2;
    w.u32_word(x.render_cycle_type_for_fog);
    w.u32_word(x.render_pri_for_fog);
    w.u32_word(x.render_type0_for_fog);
    w.u32_word(x.render_type1_for_fog);
    w.size_word(x.chain_root_links.size());
    w.size_word(x.external_lods.size());
    w.size_word(x.external_objs.size());
    write_words(w, x.chain_root_links);
    for (const auto& l : x.external_lods) w.f32(l.distance);
    for (const auto& l : x.external_lods) w.u32_word(l.ref.file_name_index);
    for (const auto& l : x.external_lods) w.u32_word(l.ref.name_index);
    write_external_refs(w, x.external_objs);
  }
  w.bytes(o.neb_extra);
  return std::move(w.data());
}

void write_element(ByteWriter& w, const Obj& o) {
  const Bytes neb = obj_neb(o);
  w.u32_word(o.tag);
  w.u32_word(o.index);
  w.u32_word(o.size_word);
  w.u32_word(o.name_index);
  w.u32_word(o.state);
  w.u32_word(o.type);
  w.u32_word(o.group);
  w.u32_word(o.pri);
  w.u32_word(o.render_cycle_type);
  w.u32_word(o.render_pri);
  w.u32_word(o.render_type0);
  w.u32_word(o.render_type1);
  w.u32_word(o.have_link_billboard);
  w.size_word(o.lods.size());
  w.size_word(o.child_links.size());
  w.u32_word(o.parent_link);
  w.u32_word(o.shape_link);
  w.u32_word(o.mat_link);
  w.u32_word(o.anim_link);
  w.u32_word(o.coll_link);
  w.size_word(neb.size());
  w.size_word(o.ueb.size());
  for (const auto& l : o.lods) w.f32(l.distance);
  for (const auto& l : o.lods) w.u32_word(l.link);
  write_words(w, o.child_links);
  w.bytes(neb);
  w.bytes(o.ueb);
  w.bytes(o.tail);
}

void write_transform(ByteWriter& w, const AnimTransform& t) {
  write_vec3(w, t.translate);
  write_vec3(w, t.rotate);
  w.u32_word(t.expand_flag);
  write_vec3(w, t.scale);
}

void write_record(ByteWriter& w, const AnimRecord& r) {
  w.u32_word(r.tag);
  w.u32_word(r.index);
  w.size_word(format::anim_record_bytes(r));
  std::visit(
      [&w](const auto& body) {
        using T = std::decay_t<decltype(body)>;
        if constexpr (std::is_same_v<T, AnimTransform>) {
          write_transform(w, body);
        } else if constexpr (std::is_same_v<T, AnimKeyBody>) {
          w.u32_word(body.key);
          w.u32_word(body.next_key);
          w.u32_word(body.interpolation);
          write_transform(w, body.transform);
        } else if constexpr (std::is_same_v<T, AnimBillboardBody>) {
          w.u32_word(body.lookat_obj);
          w.u32_word(body.upper_obj);
        } else {
          w.bytes(body.bytes);
        }
      },
      r.body);
  w.bytes(r.tail);
}

template <std::size_t N>
void write_keys(ByteWriter& w, const std::vector<Key<N>>& keys) {
  for (const auto& k : keys) {
    w.u32_word(k.interpolation);
    w.u32_word(k.key);
    for (Float32 v : k.value) w.f32(v);
    for (Float32 d : k.differential) w.f32(d);
  }
}

Bytes anim_group_neb(const AnimGroup& g) {
  ByteWriter w;
  if (g.channels) {
    const ChannelBlock& b = *g.channels;
    w.u32_word(b.use_animation_channel);
    for (int c = 0; c < kChannelCount; ++c) w.size_word(b.key_count(static_cast<Channel>(c)));
    for (const auto& t : b.targets) {
      w.u32_word(t.kind);
      w.u32_word(t.index);
    }
    for (const auto& e : b.external) {
      w.u32_word(e.file_name_index);
      w.u32_word(e.name_index);
    }
    write_keys(w, b.rotate_axis);
    write_keys(w, b.rotate_x);
    write_keys(w, b.rotate_y);
    write_keys(w, b.rotate_z);
    write_keys(w, b.orientation_xy);
    write_keys(w, b.translation);
    write_keys(w, b.unique_scale);
    write_keys(w, b.classical_scale);
  }
  w.bytes(g.neb_extra);
  return std::move(w.data());
}

void write_element(ByteWriter& w, const AnimGroup& g) {
  const Bytes neb = anim_group_neb(g);
  w.u32_word(g.tag);
  w.u32_word(g.index);
  w.u32_word(g.header_size);
  w.u32_word(g.size_word);
  w.u32_word(g.name_index);
  w.u32_word(g.anim_type);
  w.u32_word(g.frame_rate);
  w.size_word(g.records.size());
  w.u32_word(g.loop);
  w.u32_word(g.rot_order);
  w.size_word(neb.size());
  w.size_word(g.ueb.size());
  for (const auto& r : g.records) write_record(w, r);
  w.bytes(neb);
  w.bytes(g.ueb);
  w.bytes(g.tail);
}

void write_element(ByteWriter& w, const Name& n) {
  w.u32_word(n.tag);
  w.u32_word(n.index);
  w.u32_word(n.header_size);
  w.u32_word(n.size_word);
  w.bytes(n.text);
}

template <class Node>
void write_ik_tail(ByteWriter& w, const Node& node) {
  write_words(w, node.obj_index);
  write_external_refs(w, node.external_objs);
  w.bytes(node.neb);
  w.bytes(node.ueb);
  w.bytes(node.tail);
}

void write_element(ByteWriter& w, const ChainRoot& r) {
  w.u32_word(r.tag);
  w.u32_word(r.index);
  w.u32_word(r.size_word);
  w.u32_word(r.name_index);
  w.u32_word(r.type);
  w.size_word(r.obj_index.size());
  w.size_word(r.external_objs.size());
  w.u32_word(r.anim_index);
  w.u32_word(r.joint_index);
  w.size_word(r.neb.size());
  w.size_word(r.ueb.size());
  write_ik_tail(w, r);
}

void write_element(ByteWriter& w, const Joint& j) {
  w.u32_word(j.tag);
  w.u32_word(j.index);
  w.u32_word(j.size_word);
  w.u32_word(j.name_index);
  w.u32_word(j.joint_type);
  w.f32(j.length);
  write_vec3(w, j.resplane_axis);
  w.size_word(j.obj_index.size());
  w.size_word(j.external_objs.size());
  w.u32_word(j.joint_index);
  w.u32_word(j.effector_index);
  w.u32_word(j.anim_index);
  w.size_word(j.neb.size());
  w.size_word(j.ueb.size());
  write_ik_tail(w, j);
}

void write_element(ByteWriter& w, const Effector& e) {
  w.u32_word(e.tag);
  w.u32_word(e.index);
  w.u32_word(e.size_word);
  w.u32_word(e.name_index);
  w.u32_word(e.type);
  w.size_word(e.obj_index.size());
  w.size_word(e.external_objs.size());
  w.u32_word(e.anim_index);
  w.size_word(e.neb.size());
  w.size_word(e.ueb.size());
  write_ik_tail(w, e);
}

template <class E>
void write_element_list(ByteWriter& w, u32 list_tag_word, const ElementList<E>& list) {
  w.u32_word(list_tag_word);
  w.u32_word(list.frame.header_size);
  w.size_word(format::element_list_bytes(list));
  w.size_word(list.elements.size());
  w.u32_word(list.frame.neb_size);
  w.u32_word(list.frame.ueb_size);
  for (const auto& e : list.elements) w.size_word(element_bytes(e));
  for (const auto& e : list.elements) write_element(w, e);
  w.bytes(list.frame.trailer);
}

void write_list(ByteWriter& w, const List& list) {
  const u32 t = list_tag(list);
  std::visit(
      [&w, t](const auto& l) {
        using T = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<T, OpaqueList>) {
          w.bytes(l.bytes);
        } else if constexpr (std::is_same_v<T, SceneList>) {
          write_scene(w, l);
        } else {
          write_element_list(w, t, l);
        }
      },
      list);
}

// The bytes of a model whose `size` fits its size words.
std::vector<std::uint8_t> write_sized(const File& file, std::size_t size) {
  const FileHeader& h = file.header;
  ByteWriter w;
  w.reserve(size);
  w.u32_word(h.version);
  w.size_word(size);
  w.u32_word(h.header_tag);
  w.size_word(format::file_header_bytes(h));
  for (u32 n : h.list_num_byte) w.u32_word(n);
  w.size_word(format::file_header_nintendo_block_bytes(h));
  w.size_word(h.ueb.size());
  if (h.niff2_list_num_byte)
    for (u32 n : *h.niff2_list_num_byte) w.u32_word(n);
  w.bytes(h.neb_extra);
  w.bytes(h.ueb);
  w.bytes(h.tail);
  for (const auto& list : file.lists) write_list(w, list);
  return std::move(w.data());
}

}  // namespace

Result<std::vector<std::uint8_t>> try_write_file(const File& file, const WriteOptions& options) {
  const std::size_t size = format::file_bytes(file);
  const std::size_t limit = std::min<std::size_t>(options.max_output_bytes, 0xffffffffu);
  if (size > limit)
    return ReadError{
        Diagnostic::Severity::kError,
        std::string(read_error::kTooLarge),
        0,
        0,
        "FileHeader",
        "the file would be " + std::to_string(size) + " bytes, over the limit of " +
            std::to_string(limit) +
            (limit == 0xffffffffu ? " that the format's 32-bit size words describe" : "")};
  return write_sized(file, size);
}

std::vector<std::uint8_t> write_file(const File& file) {
  auto result = try_write_file(file);
  if (!result) throw std::length_error("niff2::write_file: " + result.error().message);
  return std::move(*result);
}

std::size_t written_size(const List& list) {
  return format::list_bytes(list);
}

void finalize_sizes(File& file) {
  auto finalize_elements = [](auto& list) {
    for (std::size_t i = 0; i < list.elements.size(); ++i) {
      auto& e = list.elements[i];
      e.index = static_cast<u32>(i);
      using E = std::decay_t<decltype(e)>;
      if constexpr (std::is_same_v<E, AnimGroup>) {
        e.header_size = 48;
        for (std::size_t r = 0; r < e.records.size(); ++r) e.records[r].index = static_cast<u32>(r);
      }
      if constexpr (std::is_same_v<E, Name>) {
        e.header_size = 16;
      }
      e.size_word = static_cast<u32>(element_bytes(e));
    }
    list.frame.header_size = static_cast<u32>(24 + 4 * list.elements.size());
  };
  for (auto& list : file.lists) {
    std::visit(
        [&](auto& l) {
          using T = std::decay_t<decltype(l)>;
          if constexpr (std::is_same_v<T, SceneList>) {
            l.header_size = 44;
          } else if constexpr (!std::is_same_v<T, OpaqueList>) {
            finalize_elements(l);
          }
        },
        list);
  }
  auto size_of_tag = [&file](u32 t) -> u32 {
    for (const auto& list : file.lists)
      if (list_tag(list) == t) return static_cast<u32>(written_size(list));
    return 0;
  };
  for (std::size_t i = 0; i < kNiff1ListCount; ++i)
    file.header.list_num_byte[i] = size_of_tag(kListTagByHeaderField[i]);
  if (file.header.niff2_list_num_byte) {
    for (std::size_t i = 0; i < kNiff2ListCount; ++i)
      (*file.header.niff2_list_num_byte)[i] =
          size_of_tag(kListTagByHeaderField[kNiff1ListCount + i]);
  }
}

}  // namespace niff2
