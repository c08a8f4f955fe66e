// `niff2 dump FILE`: the decoded file model as JSON. Every decoded field appears; opaque lists
// as their tag and size; undecoded byte blocks as their size and hex bytes. Floats are numbers
// (non-finite ones, which JSON cannot hold, as strings "nan", "inf", "-inf"). A name that is not
// UTF-8 is escaped with its bytes beside it (json_text.hpp, docs/cli.md).

#include <cmath>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "json_text.hpp"
#include "load.hpp"

namespace niff2 {

using nlohmann::json;

void to_json(json& j, Float32 f) {
  const float v = f;
  if (std::isnan(v))
    j = "nan";
  else if (std::isinf(v))
    j = v > 0 ? "inf" : "-inf";
  else
    j = static_cast<double>(v);
}

namespace {

json bytes_json(const Bytes& b) {
  static const char* kHex = "0123456789abcdef";
  std::string s;
  s.reserve(2 * b.size());
  for (std::uint8_t c : b) {
    s.push_back(kHex[c >> 4]);
    s.push_back(kHex[c & 15]);
  }
  return s;
}

// Adds the undecoded blocks of a structure, only when they hold bytes.
void add_block(json& j, const char* key, const Bytes& b) {
  if (!b.empty()) j[key] = bytes_json(b);
}

}  // namespace

void to_json(json& j, const ExternalRef& r) {
  j = {{"file_name_index", r.file_name_index}, {"name_index", r.name_index}};
}
void to_json(json& j, const ObjLod& l) {
  j = {{"distance", l.distance}, {"link", l.link}};
}
void to_json(json& j, const ExternalLod& l) {
  j = {{"distance", l.distance}, {"ref", l.ref}};
}
void to_json(json& j, const ConstraintTarget& t) {
  j = {{"kind", t.kind}, {"index", t.index}};
}

void to_json(json& j, const AnimTransform& t) {
  j = {{"translate", t.translate},
       {"rotate", t.rotate},
       {"expand_flag", t.expand_flag},
       {"scale", t.scale}};
}

void to_json(json& j, const AnimRecord& r) {
  j = {{"tag", r.tag}, {"index", r.index}, {"offset", r.offset}};
  std::visit(
      [&j](const auto& body) {
        using T = std::decay_t<decltype(body)>;
        if constexpr (std::is_same_v<T, AnimTransform>) {
          j["transform"] = body;
        } else if constexpr (std::is_same_v<T, AnimKeyBody>) {
          j["key"] = body.key;
          j["next_key"] = body.next_key;
          j["interpolation"] = body.interpolation;
          j["transform"] = body.transform;
        } else if constexpr (std::is_same_v<T, AnimBillboardBody>) {
          j["lookat_obj"] = body.lookat_obj;
          j["upper_obj"] = body.upper_obj;
        } else {
          j["raw"] = bytes_json(body.bytes);
        }
      },
      r.body);
  add_block(j, "tail", r.tail);
}

template <std::size_t N>
void to_json(json& j, const Key<N>& k) {
  j = {{"interpolation", k.interpolation},
       {"key", k.key},
       {"value", k.value},
       {"differential", k.differential}};
}

void to_json(json& j, const ChannelBlock& b) {
  j = {{"use_animation_channel", b.use_animation_channel},
       {"offset", b.offset},
       {"RotateAxis", b.rotate_axis},
       {"RotateX", b.rotate_x},
       {"RotateY", b.rotate_y},
       {"RotateZ", b.rotate_z},
       {"OrientationXY", b.orientation_xy},
       {"Translation", b.translation},
       {"UniqueScale", b.unique_scale},
       {"ClassicalScale", b.classical_scale}};
  json targets = json::array();
  for (int s = 0; s < kConstraintCount; ++s) {
    targets.push_back({{"slot", constraint_name(static_cast<Constraint>(s))},
                       {"kind", b.targets[static_cast<std::size_t>(s)].kind},
                       {"index", b.targets[static_cast<std::size_t>(s)].index},
                       {"external", b.external[static_cast<std::size_t>(s)]}});
  }
  j["constraints"] = targets;
}

void to_json(json& j, const AnimGroup& g) {
  j = {{"tag", g.tag},
       {"index", g.index},
       {"offset", g.offset},
       {"header_size", g.header_size},
       {"size", g.size_word},
       {"name_index", g.name_index},
       {"anim_type", g.anim_type},
       {"frame_rate", g.frame_rate},
       {"loop", g.loop},
       {"rot_order", g.rot_order},
       {"records", g.records}};
  if (g.channels) j["channels"] = *g.channels;
  add_block(j, "neb_extra", g.neb_extra);
  add_block(j, "ueb", g.ueb);
  add_block(j, "tail", g.tail);
}

void to_json(json& j, const Obj& o) {
  j = {{"tag", o.tag},
       {"index", o.index},
       {"offset", o.offset},
       {"size", o.size_word},
       {"name_index", o.name_index},
       {"state", o.state},
       {"type", o.type},
       {"group", o.group},
       {"pri", o.pri},
       {"render_cycle_type", o.render_cycle_type},
       {"render_pri", o.render_pri},
       {"render_type0", o.render_type0},
       {"render_type1", o.render_type1},
       {"have_link_billboard", o.have_link_billboard},
       {"parent_link", o.parent_link},
       {"shape_link", o.shape_link},
       {"mat_link", o.mat_link},
       {"anim_link", o.anim_link},
       {"coll_link", o.coll_link},
       {"lods", o.lods},
       {"child_links", o.child_links}};
  if (o.niff2) {
    const ObjNiff2& x = *o.niff2;
    j["niff2"] = {{"render_cycle_type_for_fog", x.render_cycle_type_for_fog},
                  {"render_pri_for_fog", x.render_pri_for_fog},
                  {"render_type0_for_fog", x.render_type0_for_fog},
                  {"render_type1_for_fog", x.render_type1_for_fog},
                  {"chain_root_links", x.chain_root_links},
                  {"external_lods", x.external_lods},
                  {"external_objs", x.external_objs}};
  }
  add_block(j, "neb_extra", o.neb_extra);
  add_block(j, "ueb", o.ueb);
  add_block(j, "tail", o.tail);
}

void to_json(json& j, const Name& n) {
  j = {{"tag", n.tag},        {"index", n.index},
       {"offset", n.offset},  {"header_size", n.header_size},
       {"size", n.size_word}, {"padded_bytes", n.text.size()}};
  cli::put_text(j, "name", n.str());  // bytes that are not UTF-8 escaped, docs/cli.md
}

template <class Node>
void ik_common(json& j, const Node& n) {
  j["tag"] = n.tag;
  j["index"] = n.index;
  j["offset"] = n.offset;
  j["size"] = n.size_word;
  j["name_index"] = n.name_index;
  j["anim_index"] = n.anim_index;
  j["obj_index"] = n.obj_index;
  j["external_objs"] = n.external_objs;
  add_block(j, "neb", n.neb);
  add_block(j, "ueb", n.ueb);
  add_block(j, "tail", n.tail);
}

void to_json(json& j, const ChainRoot& r) {
  j = json::object();
  ik_common(j, r);
  j["type"] = r.type;
  j["joint_index"] = r.joint_index;
}

void to_json(json& j, const Joint& jt) {
  j = json::object();
  ik_common(j, jt);
  j["joint_type"] = jt.joint_type;
  j["length"] = jt.length;
  j["resplane_axis"] = jt.resplane_axis;
  j["joint_index"] = jt.joint_index;
  j["effector_index"] = jt.effector_index;
}

void to_json(json& j, const Effector& e) {
  j = json::object();
  ik_common(j, e);
  j["type"] = e.type;
}

void to_json(json& j, const SceneList& s) {
  j = {{"header_size", s.header_size}, {"cfg", s.cfg},
       {"name_index", s.name_index},   {"obj_links", s.obj_links},
       {"env_links", s.env_links},     {"cam_links", s.cam_links},
       {"light_links", s.light_links}, {"offset", s.offset}};
  if (s.niff2) {
    j["niff2"] = {{"chain_root_links", s.niff2->chain_root_links},
                  {"external_objs", s.niff2->external_objs},
                  {"external_envs", s.niff2->external_envs},
                  {"external_cams", s.niff2->external_cams},
                  {"external_lights", s.niff2->external_lights}};
  }
  add_block(j, "neb_extra", s.neb_extra);
  add_block(j, "ueb", s.ueb);
  add_block(j, "tail", s.tail);
}

template <class E>
void to_json(json& j, const ElementList<E>& l) {
  j = {{"header_size", l.frame.header_size},
       {"neb_size", l.frame.neb_size},
       {"ueb_size", l.frame.ueb_size},
       {"offset", l.frame.offset},
       {"elements", l.elements}};
  add_block(j, "trailer", l.frame.trailer);
}

json file_json(const File& file) {
  const FileHeader& h = file.header;
  json header = {
      {"version", h.version}, {"header_tag", h.header_tag}, {"list_num_byte", h.list_num_byte}};
  if (h.niff2_list_num_byte) header["niff2_list_num_byte"] = *h.niff2_list_num_byte;
  add_block(header, "neb_extra", h.neb_extra);
  add_block(header, "ueb", h.ueb);
  add_block(header, "tail", h.tail);
  json lists = json::array();
  for (const auto& list : file.lists) {
    json l;
    std::visit(
        [&l](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, OpaqueList>) {
            l = {{"decoded", false}, {"size", x.bytes.size()}, {"offset", x.offset}};
          } else {
            l = x;
            l["decoded"] = true;
          }
        },
        list);
    l["tag"] = list_tag(list);
    l["list"] = list_name(list_tag(list));
    lists.push_back(std::move(l));
  }
  return {{"header", header}, {"lists", lists}};
}

}  // namespace niff2

namespace {

void run_dump(const std::string& path, int& exit_code) {
  auto loaded = niff2::cli::load(path);
  if (!loaded) {
    exit_code = 2;
    return;
  }
  std::cout << niff2::file_json(loaded->file).dump(1) << '\n';
  exit_code = 0;
}

}  // namespace

void register_dump_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("dump", "The decoded file model as JSON");
  auto path = std::make_shared<std::string>();
  cmd->add_option("FILE", *path, "NIFF file")->required();
  cmd->callback([path, &exit_code] { run_dump(*path, exit_code); });
}
