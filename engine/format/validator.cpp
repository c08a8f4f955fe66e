// The format validator (include/niff2/validate.hpp). Each check names the rule it applies:
// niff2-anim-format.md (§ numbers) and SEMANTICS.md ("S§"). docs/validation.md lists every code.
//
// Sizes are recomputed here from the model, independently of the writer: an element "occupies"
// the bytes the reader placed for it (equal to what the writer emits for it).

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

#include "niff2/validate.hpp"

namespace niff2 {
namespace {

using Severity = Diagnostic::Severity;

std::string hex32(u32 v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

std::string num(std::uint64_t v) {
  return std::to_string(v);
}

std::string indexed(std::string_view name, std::uint64_t i) {
  return std::string(name) + "[" + num(i) + "]";
}

// The absolute offset of a field `delta` bytes into a block read at `block`; 0 for a block built
// in code (the Scene uses the same convention).
std::size_t at(std::size_t block, std::size_t delta) {
  return block == 0 ? 0 : block + delta;
}

u32 load_be32(const Bytes& b, std::size_t off) {
  return (u32{b[off]} << 24) | (u32{b[off + 1]} << 16) | (u32{b[off + 2]} << 8) | u32{b[off + 3]};
}

int physical_rank(u32 list_tag_word) {
  for (std::size_t i = 0; i < kListTagPhysicalOrder.size(); ++i)
    if (kListTagPhysicalOrder[i] == list_tag_word) return static_cast<int>(i);
  return -1;
}

// "Obj" for ObjList, "Color" for ColorList: the element name in paths.
std::string element_name(u32 list_tag_word) {
  switch (list_tag_word) {
    case tag::kExternalNameList:
      return "ExternalName";
    default:
      break;
  }
  std::string n = list_name(list_tag_word);
  if (n.size() > 4 && n.compare(n.size() - 4, 4, "List") == 0) n.resize(n.size() - 4);
  return n;
}

constexpr std::array<const char*, kListCount> kNumByteField = {
    "scene_list_num_byte",         "env_list_num_byte",
    "cam_list_num_byte",           "light_list_num_byte",
    "obj_list_num_byte",           "shape_list_num_byte",
    "vtx_list_num_byte",           "color_list_num_byte",
    "vector_list_num_byte",        "st_list_num_byte",
    "tri_list_num_byte",           "part_list_num_byte",
    "mat_list_num_byte",           "tex_list_num_byte",
    "tex_img_list_num_byte",       "anim_list_num_byte",
    "coll_list_num_byte",          "switch_list_num_byte",
    "name_list_num_byte",          "ci_img_list_num_byte",
    "color_palette_list_num_byte", "envelope_list_num_byte",
    "cluster_list_num_byte",       "weight_list_num_byte",
    "chain_root_list_num_byte",    "joint_list_num_byte",
    "effector_list_num_byte",      "external_name_list_num_byte",
};

constexpr std::array<const char*, kChannelCount> kCountField = {
    "rotate_axis_num",    "rotate_x_num",    "rotate_y_num",     "rotate_z_num",
    "orientation_xy_num", "translation_num", "unique_scale_num", "classical_scale_num",
};

bool is_rotation_order(u32 v) {
  switch (v) {
    case rot_order::kXYZ:
    case rot_order::kXZY:
    case rot_order::kYXZ:
    case rot_order::kYZX:
    case rot_order::kZXY:
    case rot_order::kZYX:
      return true;
    default:
      return false;
  }
}

// ---- bytes each part occupies -----------------------------------------------------------------

std::size_t scene_neb_bytes(const SceneList& s) {
  std::size_t n = s.neb_extra.size();
  if (s.niff2) {
    const SceneNiff2& x = *s.niff2;
    n += 20 + 4 * x.chain_root_links.size() +
         8 * (x.external_objs.size() + x.external_envs.size() + x.external_cams.size() +
              x.external_lights.size());
  }
  return n;
}

std::size_t scene_link_bytes(const SceneList& s) {
  return 4 * (s.obj_links.size() + s.env_links.size() + s.cam_links.size() + s.light_links.size());
}

std::size_t scene_bytes(const SceneList& s) {
  return 44 + scene_link_bytes(s) + scene_neb_bytes(s) + s.ueb.size() + s.tail.size();
}

std::size_t obj_neb_bytes(const Obj& o) {
  std::size_t n = o.neb_extra.size();
  if (o.niff2)
    n += 28 + 4 * o.niff2->chain_root_links.size() + 12 * o.niff2->external_lods.size() +
         8 * o.niff2->external_objs.size();
  return n;
}

std::size_t element_bytes(const Obj& o) {
  return 0x58 + 8 * o.lods.size() + 4 * o.child_links.size() + obj_neb_bytes(o) + o.ueb.size() +
         o.tail.size();
}

std::size_t body_bytes(const AnimRecord& r) {
  return std::visit(
      [](const auto& body) -> std::size_t {
        using T = std::decay_t<decltype(body)>;
        if constexpr (std::is_same_v<T, AnimTransform>) return 40;
        if constexpr (std::is_same_v<T, AnimKeyBody>) return 52;
        if constexpr (std::is_same_v<T, AnimBillboardBody>) return 8;
        if constexpr (std::is_same_v<T, AnimRawBody>) return body.bytes.size();
      },
      r.body);
}

std::size_t record_bytes(const AnimRecord& r) {
  return 12 + body_bytes(r) + r.tail.size();
}

std::size_t key_bytes(const ChannelBlock& b) {
  std::size_t n = 0;
  for (int c = 0; c < kChannelCount; ++c)
    n += b.key_count(static_cast<Channel>(c)) * channel_record_size(static_cast<Channel>(c));
  return n;
}

std::size_t group_neb_bytes(const AnimGroup& g) {
  return (g.channels ? 148 + key_bytes(*g.channels) : 0) + g.neb_extra.size();
}

std::size_t element_bytes(const AnimGroup& g) {
  std::size_t n = 48 + group_neb_bytes(g) + g.ueb.size() + g.tail.size();
  for (const auto& r : g.records) n += record_bytes(r);
  return n;
}

std::size_t element_bytes(const Name& n) {
  return 16 + n.text.size();
}

template <class Node>
std::size_t ik_bytes(const Node& n, std::size_t fixed) {
  return fixed + 4 * n.obj_index.size() + 8 * n.external_objs.size() + n.neb.size() + n.ueb.size() +
         n.tail.size();
}
std::size_t element_bytes(const ChainRoot& r) {
  return ik_bytes(r, 44);
}
std::size_t element_bytes(const Joint& j) {
  return ik_bytes(j, 64);
}
std::size_t element_bytes(const Effector& e) {
  return ik_bytes(e, 40);
}

template <class E>
std::size_t list_bytes(const ElementList<E>& l) {
  std::size_t n = 24 + 4 * l.elements.size() + l.frame.trailer.size();
  for (const auto& e : l.elements) n += element_bytes(e);
  return n;
}

std::size_t list_bytes(const List& list) {
  return std::visit(
      [](const auto& l) -> std::size_t {
        using T = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<T, OpaqueList>) {
          return l.bytes.size();
        } else if constexpr (std::is_same_v<T, SceneList>) {
          return scene_bytes(l);
        } else {
          return list_bytes(l);
        }
      },
      list);
}

std::size_t list_offset(const List& list) {
  return std::visit(
      [](const auto& l) -> std::size_t {
        using T = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<T, OpaqueList> || std::is_same_v<T, SceneList>) {
          return l.offset;
        } else {
          return l.frame.offset;
        }
      },
      list);
}

// ---- the checks -----------------------------------------------------------------------------

class Validator {
 public:
  Validator(const File& file, std::size_t file_index)
      : f_(file),
        fi_(file_index),
        niff2_(file.header.is_niff2()),
        objs_(count(file.objs())),
        anims_(count(file.anims())),
        names_(count(file.names())),
        chain_roots_(count(file.chain_roots())),
        joints_(count(file.joints())),
        effectors_(count(file.effectors())),
        external_names_(count(file.external_names())) {}

  std::vector<Diagnostic> run() {
    check_header();
    check_list_sequence();
    bool seen[64] = {};
    for (const List& list : f_.lists) {
      const u32 t = list_tag(list);
      const bool first = physical_rank(t) >= 0 && !seen[(t >> 16) & 0x3f];
      if (physical_rank(t) >= 0) seen[(t >> 16) & 0x3f] = true;
      std::visit([&](const auto& l) { check_list(l, first); }, list);
    }
    std::stable_sort(out_.begin(), out_.end(),
                     [](const Diagnostic& a, const Diagnostic& b) { return a.offset < b.offset; });
    return std::move(out_);
  }

 private:
  void report(Severity s, std::string code, std::size_t offset, std::string path,
              std::string message) {
    out_.push_back(
        Diagnostic{s, std::move(code), fi_, offset, std::move(path), std::move(message)});
  }
  void error(std::string code, std::size_t offset, std::string path, std::string message) {
    report(Severity::kError, std::move(code), offset, std::move(path), std::move(message));
  }
  void warning(std::string code, std::size_t offset, std::string path, std::string message) {
    report(Severity::kWarning, std::move(code), offset, std::move(path), std::move(message));
  }

  // S§8.13: an index past its list is link-out-of-range; 0xffffffff is "no link" (§1).
  void link(u32 value, std::size_t limit, std::string_view list, std::size_t offset,
            const std::string& element_path, const std::string& field) {
    if (value == kNone || value < limit) return;
    error("link-out-of-range", offset, element_path + "/" + field,
          field + " " + num(value) + " is past the end of the " + std::string(list) + " (" +
              num(limit) + (limit == 1 ? " element)" : " elements)"));
  }
  void name_link(u32 value, std::size_t offset, const std::string& path, const std::string& field) {
    link(value, names_, "NameList", offset, path, field);
  }
  void external_link(u32 value, std::size_t offset, const std::string& path,
                     const std::string& field) {
    link(value, external_names_, "ExternalNameList", offset, path, field);
  }
  // (file name index, name index) arrays stored one after the other, starting at `offset`.
  void external_refs(const std::vector<ExternalRef>& refs, std::size_t offset,
                     const std::string& path, const std::string& prefix) {
    for (std::size_t k = 0; k < refs.size(); ++k) {
      external_link(refs[k].file_name_index, at(offset, 4 * k), path,
                    indexed(prefix + "_file_name_index", k));
      external_link(refs[k].name_index, at(offset, 4 * (refs.size() + k)), path,
                    indexed(prefix + "_name_index", k));
    }
  }
  void slack(std::size_t bytes, std::size_t offset, const std::string& path,
             const std::string& where) {
    if (bytes == 0) return;
    warning("block-slack", offset, path, num(bytes) + " undecoded bytes " + where);
  }
  void element_head(u32 tag_word, u32 expected_tag, const char* tag_name, u32 index,
                    std::size_t position, const char* index_field, std::size_t offset,
                    const std::string& path) {
    if (tag_word != expected_tag)
      error("bad-tag", at(offset, 0), path,
            "tag is " + hex32(tag_word) + ", expected " + tag_name + " " + hex32(expected_tag));
    if (index != position)
      error("index-mismatch", at(offset, 4), path,
            std::string(index_field) + " is " + num(index) + " at position " + num(position));
  }
  void size_word(u32 word, std::size_t bytes, const char* field, std::size_t offset,
                 const std::string& path) {
    if (word != bytes)
      error("size-mismatch", offset, path,
            std::string(field) + " is " + num(word) + ", the element occupies " + num(bytes) +
                " bytes");
  }

  // §2.1: header tag, NIFF2 block, slack.
  void check_header() {
    const FileHeader& h = f_.header;
    const std::string path = "FileHeader";
    if (h.header_tag != tag::kFileHeader)
      error("bad-tag", 8, path, "header_tag is " + hex32(h.header_tag) + ", expected TAG_HEADER 0");
    const std::size_t neb = (h.niff2_list_num_byte ? 36 : 0) + h.neb_extra.size();
    if (niff2_ && !h.niff2_list_num_byte) {
      error("bad-header-size", 0x5c, path,
            "version " + hex32(h.version) +
                " is NIFF 2.0 but the FileHeader NintendoExtensionBlock is " + num(neb) +
                " bytes; its nine *_num_byte words need 36");
    } else if (h.niff2_list_num_byte) {
      slack(h.neb_extra.size(), 0x64 + 36, path,
            "after the NIFF 2.0 words of the FileHeader NintendoExtensionBlock");
    } else {
      slack(h.neb_extra.size(), 0x64, path, "in the FileHeader NintendoExtensionBlock");
    }
    slack(h.tail.size(), 100 + neb + h.ueb.size(), path,
          "between the FileHeader's blocks and file_header_num_byte " +
              num(100 + neb + h.ueb.size() + h.tail.size()));
  }

  // §2.2: list tags, physical order, duplicates; §2.1: *_num_byte against each list.
  void check_list_sequence() {
    int max_rank = -1;
    std::string max_name;
    bool seen[64] = {};
    for (const List& list : f_.lists) {
      const u32 t = list_tag(list);
      const std::size_t off = list_offset(list);
      const int rank = physical_rank(t);
      if (rank < 0) {
        error("bad-tag", off, list_name(t), "list tag " + hex32(t) + " is not a NIFF list");
        continue;
      }
      if (seen[(t >> 16) & 0x3f])
        error("duplicate-list", off, list_name(t),
              "a second " + list_name(t) + "; only the first is read");
      seen[(t >> 16) & 0x3f] = true;
      if (rank < max_rank)
        error("list-order", off, list_name(t),
              list_name(t) + " follows " + max_name + "; the physical order puts it before");
      if (rank > max_rank) {
        max_rank = rank;
        max_name = list_name(t);
      }
    }
    const FileHeader& h = f_.header;
    for (std::size_t i = 0; i < kListCount; ++i) {
      const u32 t = kListTagByHeaderField[i];
      const List* present = nullptr;
      for (const List& l : f_.lists)
        if (list_tag(l) == t) {
          present = &l;
          break;
        }
      const bool niff2_field = i >= kNiff1ListCount;
      if (niff2_field && !h.niff2_list_num_byte) {
        if (present)
          error("list-size-mismatch", 0x5c, "FileHeader",
                "the file has a " + list_name(t) +
                    " but the FileHeader has no NIFF 2.0 block to hold " + kNumByteField[i]);
        continue;
      }
      const u32 declared =
          niff2_field ? (*h.niff2_list_num_byte)[i - kNiff1ListCount] : h.list_num_byte[i];
      const std::size_t field_off = niff2_field ? 0x64 + 4 * (i - kNiff1ListCount) : 0x10 + 4 * i;
      if (present) {
        const std::size_t actual = list_bytes(*present);
        if (declared != actual)
          error("list-size-mismatch", field_off, "FileHeader",
                std::string(kNumByteField[i]) + " is " + num(declared) + ", the " + list_name(t) +
                    " is " + num(actual) + " bytes");
      } else if (declared != 0) {
        error("list-size-mismatch", field_off, "FileHeader",
              std::string(kNumByteField[i]) + " is " + num(declared) + " but the file has no " +
                  list_name(t));
      }
    }
  }

  // ---- opaque lists: the header words, from the bytes (§2.3, S§8.24) --------------------------
  void check_list(const OpaqueList& l, bool /*first*/) {
    // An unknown tag is reported as bad-tag (layout unknown); a second SceneList as
    // duplicate-list (its header is not the common one).
    if (physical_rank(l.tag) < 0 || l.tag == tag::kSceneList) return;
    const std::string path = list_name(l.tag);
    const Bytes& b = l.bytes;
    const bool two_counts = l.tag == tag::kColorList || l.tag == tag::kVectorList;
    const std::size_t base = two_counts ? 28 : 24;
    if (b.size() < base) {
      error("bad-header-size", at(l.offset, 0), path,
            two_counts
                ? path + " of " + num(b.size()) + " bytes; an empty " + path +
                      " is 28 bytes (tag, 28, 28, 0, 0, 0, 0): it has two counts"
                : path + " of " + num(b.size()) + " bytes cannot hold the 24-byte list header");
      return;
    }
    auto word = [&b](std::size_t i) { return load_be32(b, 4 * i); };
    if (word(0) != l.tag)
      error("bad-tag", at(l.offset, 0), path,
            "list tag word " + hex32(word(0)) + " differs from " + hex32(l.tag));
    if (word(2) != b.size())
      error("size-mismatch", at(l.offset, 8), path,
            "list_size is " + num(word(2)) + ", the list occupies " + num(b.size()) + " bytes");
    const std::uint64_t n1 = word(3), n2 = two_counts ? word(4) : 0, n = n1 + n2;
    const std::uint64_t neb = word(two_counts ? 5 : 4), ueb = word(two_counts ? 6 : 5);
    const std::uint64_t header = base + 4 * n;
    if (word(1) != header)
      error("bad-header-size", at(l.offset, 4), path,
            "list_header_size is " + num(word(1)) +
                (two_counts ? ", 28 + 4·(" + num(n1) + " + " + num(n2) + ") = "
                            : ", 24 + 4·" + num(n) + " = ") +
                num(header));
    if (header > b.size()) {
      error("size-mismatch", at(l.offset, 12), path,
            num(n) + " elements need a " + num(header) + "-byte header; the list has " +
                num(b.size()) + " bytes");
      return;
    }
    std::uint64_t elements = 0;
    for (std::uint64_t i = 0; i < n; ++i) elements += load_be32(b, base + 4 * i);
    const std::uint64_t trailer = b.size() - std::min<std::uint64_t>(b.size(), header + elements);
    if (header + elements > b.size() || neb + ueb != trailer)
      error(
          "size-mismatch", at(l.offset, two_counts ? 0x14 : 0x10), path,
          "nintendo_extension_block_size " + num(neb) + " + user_extension_block_size " + num(ueb) +
              " = " + num(neb + ueb) + " bytes, but the " + num(b.size()) + "-byte list has " +
              (header + elements > b.size() ? "elements of " + num(elements) + " bytes after its " +
                                                  num(header) + "-byte header, past its end"
                                            : num(trailer) + " bytes after its last element"));
    // Elements: tag and this_*_index (ColorList/VectorList number each of their two kinds).
    const std::string ename = element_name(l.tag);
    std::uint64_t pos = header;
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::uint64_t size = load_be32(b, base + 4 * i);
      if (size < 8 || pos + size > b.size()) break;
      const std::string epath = path + "/" + indexed(ename, i);
      const u32 etag = load_be32(b, pos), eindex = load_be32(b, pos + 4);
      const bool second_kind = two_counts && i >= n1;
      bool tag_ok;
      if (two_counts) {
        tag_ok = etag == (l.tag | (second_kind ? 0x200u : 0x100u));
      } else {
        tag_ok =
            (etag & 0xffff0000u) == l.tag && (etag & 0xffffu) >= 0x100 && (etag & 0xffffu) <= 0x1ff;
      }
      if (!tag_ok)
        error("bad-tag", at(l.offset, pos), epath,
              "element tag " + hex32(etag) + " does not belong to the " + path);
      const std::uint64_t want = second_kind ? i - n1 : i;
      if (eindex != want)
        error("index-mismatch", at(l.offset, pos + 4), epath,
              "element index is " + num(eindex) + " at position " + num(want));
      pos += size;
    }
  }

  // ---- SceneList (§9.2) -----------------------------------------------------------------------
  void check_list(const SceneList& s, bool first) {
    if (!first) return;
    const std::string path = "SceneList";
    if (s.header_size != 44)
      error("bad-header-size", at(s.offset, 4), path,
            "scene_header_size is " + num(s.header_size) + ", expected 44");
    name_link(s.name_index, at(s.offset, 0x10), path, "scene_name_index");
    for (std::size_t k = 0; k < s.obj_links.size(); ++k)
      link(s.obj_links[k], objs_, "ObjList", at(s.offset, 44 + 4 * k), path,
           indexed("scene_obj_link", k));
    const std::size_t neb_at = 44 + scene_link_bytes(s);
    std::size_t decoded = 0;
    if (s.niff2) {
      const SceneNiff2& x = *s.niff2;
      std::size_t p = neb_at + 20;
      for (std::size_t k = 0; k < x.chain_root_links.size(); ++k)
        link(x.chain_root_links[k], chain_roots_, "ChainRootList", at(s.offset, p + 4 * k), path,
             indexed("scene_chain_root_link_index", k));
      p += 4 * x.chain_root_links.size();
      const std::pair<const std::vector<ExternalRef>*, const char*> groups[] = {
          {&x.external_objs, "external_obj"},
          {&x.external_envs, "external_env"},
          {&x.external_cams, "external_cam"},
          {&x.external_lights, "external_light"}};
      for (const auto& [refs, prefix] : groups) {
        external_refs(*refs, at(s.offset, p), path, prefix);
        p += 8 * refs->size();
      }
      decoded = p - neb_at;
    }
    extension_block("SceneList", s.niff2.has_value(), 20, s.neb_extra.size(), at(s.offset, 0x24),
                    at(s.offset, neb_at + decoded), path);
    slack(s.tail.size(), at(s.offset, neb_at + scene_neb_bytes(s) + s.ueb.size()), path,
          "after the SceneList's UserExtensionBlock");
  }

  // An element's NintendoExtensionBlock: a NIFF 2.0 file needs at least `minimum` bytes when
  // the block is there at all; bytes beyond what is decoded are slack.
  void extension_block(const std::string& what, bool decoded, std::size_t minimum,
                       std::size_t extra, std::size_t size_word_offset, std::size_t extra_offset,
                       const std::string& path) {
    if (extra == 0) return;
    if (!decoded && niff2_ && extra < minimum) {
      error("bad-block-size", size_word_offset, path,
            what + " NintendoExtensionBlock of " + num(extra) +
                " bytes is too short for its NIFF 2.0 fields (" + num(minimum) + " bytes)");
      return;
    }
    slack(extra, extra_offset, path,
          decoded ? "after the NIFF 2.0 fields of the " + what + " NintendoExtensionBlock"
                  : "in the " + what + " NintendoExtensionBlock");
  }

  // ---- element lists (§2.3) -------------------------------------------------------------------
  template <class E>
  void check_frame(const ElementList<E>& l, const std::string& path) {
    const std::size_t n = l.elements.size();
    if (l.frame.header_size != 24 + 4 * n)
      error("bad-header-size", at(l.frame.offset, 4), path,
            "list_header_size is " + num(l.frame.header_size) + ", 24 + 4·" + num(n) + " = " +
                num(24 + 4 * n));
    const std::uint64_t declared = std::uint64_t{l.frame.neb_size} + l.frame.ueb_size;
    if (declared != l.frame.trailer.size())
      error("size-mismatch", at(l.frame.offset, 0x10), path,
            "nintendo_extension_block_size " + num(l.frame.neb_size) +
                " + user_extension_block_size " + num(l.frame.ueb_size) + " = " + num(declared) +
                " bytes, but " + num(l.frame.trailer.size()) + " bytes follow the last element");
  }

  template <class E>
  void check_list(const ElementList<E>& l, bool first) {
    if (!first) return;
    std::string path;
    if constexpr (std::is_same_v<E, Obj>) path = "ObjList";
    if constexpr (std::is_same_v<E, AnimGroup>) path = "AnimList";
    if constexpr (std::is_same_v<E, Name>) path = "NameList";
    if constexpr (std::is_same_v<E, ChainRoot>) path = "ChainRootList";
    if constexpr (std::is_same_v<E, Joint>) path = "JointList";
    if constexpr (std::is_same_v<E, Effector>) path = "EffectorList";
    check_frame(l, path);
    for (std::size_t i = 0; i < l.elements.size(); ++i) check(l.elements[i], i, path);
  }

  void check_list(const ExternalNameList& l, bool first) {
    if (!first) return;
    check_frame(l, "ExternalNameList");
    for (std::size_t i = 0; i < l.elements.size(); ++i)
      check_name(l.elements[i], i, "ExternalNameList/" + indexed("ExternalName", i), true);
  }

  // ---- Obj (§9.1) -----------------------------------------------------------------------------
  void check(const Obj& o, std::size_t i, const std::string& list_path) {
    const std::string path = list_path + "/" + indexed("Obj", i);
    const std::size_t off = o.offset;
    element_head(o.tag, tag::kObj, "TAG_OBJ", o.index, i, "this_obj_index", off, path);
    size_word(o.size_word, element_bytes(o), "obj_size", at(off, 8), path);
    name_link(o.name_index, at(off, 0x0c), path, "obj_name_index");
    link(o.parent_link, objs_, "ObjList", at(off, 0x3c), path, "obj_parent_link");
    link(o.anim_link, anims_, "AnimList", at(off, 0x48), path, "obj_anim_link");
    const std::size_t lod_n = o.lods.size();
    for (std::size_t k = 0; k < lod_n; ++k)
      link(o.lods[k].link, objs_, "ObjList", at(off, 0x58 + 4 * lod_n + 4 * k), path,
           indexed("obj_lod_link", k));
    for (std::size_t k = 0; k < o.child_links.size(); ++k)
      link(o.child_links[k], objs_, "ObjList", at(off, 0x58 + 8 * lod_n + 4 * k), path,
           indexed("obj_child_link", k));
    const std::size_t neb_at = 0x58 + 8 * lod_n + 4 * o.child_links.size();
    std::size_t decoded = 0;
    if (o.niff2) {
      const ObjNiff2& x = *o.niff2;
      std::size_t p = neb_at + 28;
      for (std::size_t k = 0; k < x.chain_root_links.size(); ++k)
        link(x.chain_root_links[k], chain_roots_, "ChainRootList", at(off, p + 4 * k), path,
             indexed("obj_chain_root_link", k));
      p += 4 * x.chain_root_links.size();
      const std::size_t el = x.external_lods.size();
      for (std::size_t k = 0; k < el; ++k) {
        external_link(x.external_lods[k].ref.file_name_index, at(off, p + 4 * el + 4 * k), path,
                      indexed("external_obj_lod_file_name_index", k));
        external_link(x.external_lods[k].ref.name_index, at(off, p + 8 * el + 4 * k), path,
                      indexed("external_obj_lod_name_index", k));
      }
      p += 12 * el;
      external_refs(x.external_objs, at(off, p), path, "external_obj");
      p += 8 * x.external_objs.size();
      decoded = p - neb_at;
    }
    extension_block("Obj", o.niff2.has_value(), 28, o.neb_extra.size(), at(off, 0x50),
                    at(off, neb_at + decoded), path);
    slack(o.tail.size(), at(off, neb_at + obj_neb_bytes(o) + o.ueb.size()), path,
          "after the Obj's UserExtensionBlock, inside its size");
  }

  // ---- AnimGroup (§4, §5, §6, §7) -------------------------------------------------------------
  void check(const AnimGroup& g, std::size_t i, const std::string& list_path) {
    const std::string path = list_path + "/" + indexed("AnimGroup", i);
    const std::size_t off = g.offset;
    element_head(g.tag, tag::kAnimGroup, "TAG_ANIM_GROUP", g.index, i, "this_anim_group_index", off,
                 path);
    if (g.header_size != 48)  // S§8.25
      warning("anim-group-header-size", at(off, 8), path,
              "anim_group_header_size is " + num(g.header_size) +
                  "; the header is 48 bytes and is read as such");
    size_word(g.size_word, element_bytes(g), "anim_group_size", at(off, 0x0c), path);
    name_link(g.name_index, at(off, 0x10), path, "anim_name_index");
    if (!is_rotation_order(g.rot_order))  // S§2
      error("bad-rotation-order", at(off, 0x24), path,
            "anim_rot_mtx_order " + hex32(g.rot_order) +
                " is not one of the six rotation orders; evaluated as XYZ");
    check_records(g, path);
    std::size_t neb_at = 48;
    for (const auto& r : g.records) neb_at += record_bytes(r);
    if (g.channels) check_channels(*g.channels, path);
    extension_block(
        "AnimGroup", g.channels.has_value(), 148, g.neb_extra.size(), at(off, 0x28),
        g.channels ? at(g.channels->offset, 148 + key_bytes(*g.channels)) : at(off, neb_at), path);
    slack(g.tail.size(), at(off, neb_at + group_neb_bytes(g) + g.ueb.size()), path,
          "after the AnimGroup's UserExtensionBlock, inside its size");
  }

  static const char* record_tag_name(u32 t) {
    switch (t) {
      case tag::kAnimStatic:
        return "TAG_ANIM_STATIC";
      case tag::kAnimFull:
        return "TAG_ANIM_FULL";
      case tag::kAnimKey:
        return "TAG_ANIM_KEY";
      case tag::kAnimBillboardObj:
        return "TAG_ANIM_BILLBOARD_OBJ";
      default:
        return nullptr;
    }
  }

  // S§2.1, S§8.7: every record of every group (anim_num = 0 is never in error).
  void check_records(const AnimGroup& g, const std::string& path) {
    u32 expected = 0;
    const char* type_name = nullptr;
    switch (g.anim_type) {
      case 0:
        expected = tag::kAnimStatic, type_name = "ANIM_TYPE_STATIC";
        break;
      case 2:
        expected = tag::kAnimFull, type_name = "ANIM_TYPE_FULL";
        break;
      case 3:
        expected = tag::kAnimKey, type_name = "ANIM_TYPE_KEY";
        break;
      case 4:
        expected = tag::kAnimBillboardObj, type_name = "ANIM_TYPE_BILLBOARD_OBJ";
        break;
      default:
        break;
    }
    struct KeyRef {
      std::size_t record;
      const AnimKeyBody* body;
    };
    std::vector<KeyRef> keys;
    for (std::size_t j = 0; j < g.records.size(); ++j) {
      const AnimRecord& r = g.records[j];
      const std::string rpath = path + "/" + indexed("Anim", j);
      const char* tname = record_tag_name(r.tag);
      const std::size_t layout = r.tag == tag::kAnimKey            ? 64
                                 : r.tag == tag::kAnimBillboardObj ? 20
                                                                   : 52;
      bool body_ok = false;
      if (r.tag == tag::kAnimStatic || r.tag == tag::kAnimFull)
        body_ok = std::holds_alternative<AnimTransform>(r.body);
      else if (r.tag == tag::kAnimKey)
        body_ok = std::holds_alternative<AnimKeyBody>(r.body);
      else if (r.tag == tag::kAnimBillboardObj)
        body_ok = std::holds_alternative<AnimBillboardBody>(r.body);
      if (!tname) {
        error("bad-anim-record", at(r.offset, 0), rpath,
              "anim_tag " + hex32(r.tag) + " is not a record tag with a layout" +
                  (r.tag == tag::kAnimFrame ? " (TAG_ANIM_FRAME has none)" : ""));
      } else if (!type_name) {
        error("bad-anim-record", at(r.offset, 0), rpath,
              "anim_type " + num(g.anim_type) +
                  " is not STATIC, FULL, KEY or BILLBOARD_OBJ, so no record matches it");
      } else if (r.tag != expected) {
        error("bad-anim-record", at(r.offset, 0), rpath,
              std::string(tname) + " record in an " + type_name + " group");
      } else if (!body_ok) {
        error("bad-anim-record", at(r.offset, 0), rpath,
              std::holds_alternative<AnimRawBody>(r.body)
                  ? "anim_size " + num(record_bytes(r)) + " is shorter than the " + num(layout) +
                        "-byte " + tname + " layout"
                  : std::string("the record's body does not have the ") + tname + " layout");
      }
      if (r.index != j)
        error("index-mismatch", at(r.offset, 4), rpath,
              "this_anim_index is " + num(r.index) + " at position " + num(j));
      slack(r.tail.size(), at(r.offset, 12 + body_bytes(r)), rpath,
            "after the record's layout, inside its anim_size");
      if (const auto* k = std::get_if<AnimKeyBody>(&r.body)) {
        switch (k->interpolation) {
          case interp1::kStatic:
          case interp1::kLinear:
          case interp1::kSlowIn:
          case interp1::kSlowOut:
          case interp1::kSlow:
            break;
          default:  // S§8.2
            error("bad-interpolation", at(r.offset, 0x14), rpath,
                  "interpolation_type " + num(k->interpolation) +
                      " is not STATIC (0), LINEAR (1), SLOWIN (2), SLOWOUT (4) or SLOW (6)");
        }
        keys.push_back({j, k});
      }
      if (const auto* bb = std::get_if<AnimBillboardBody>(&r.body)) {  // S§8.6
        const std::pair<u32, const char*> links[] = {{bb->lookat_obj, "lookat_obj_index"},
                                                     {bb->upper_obj, "upper_obj_index"}};
        for (std::size_t k = 0; k < 2; ++k) {
          const auto [value, field] = links[k];
          if (value != kNone && value >= objs_)
            error("constraint-target-out-of-range", at(r.offset, 0x0c + 4 * k), rpath,
                  std::string(field) + " " + num(value) + " is past the end of the ObjList (" +
                      num(objs_) + " Objs)");
        }
      }
    }
    // S§1, S§8.1: KEY records' keys strictly increase; next_key names the following key.
    for (std::size_t n = 0; n < keys.size(); ++n) {
      const AnimRecord& r = g.records[keys[n].record];
      const std::string rpath = path + "/" + indexed("Anim", keys[n].record);
      if (n > 0 && keys[n].body->key <= keys[n - 1].body->key)
        error("keys-not-increasing", at(r.offset, 0x0c), rpath,
              "key " + num(keys[n].body->key) + " follows key " + num(keys[n - 1].body->key));
      const u32 want = n + 1 < keys.size() ? keys[n + 1].body->key : kNone;
      if (keys[n].body->next_key != want)
        warning("next-key-mismatch", at(r.offset, 0x10), rpath,
                "next_key is " +
                    (keys[n].body->next_key == kNone ? std::string("0xffffffff")
                                                     : num(keys[n].body->next_key)) +
                    (n + 1 < keys.size() ? ", the next record's key is " + num(want)
                                         : "; the last KEY record holds 0xffffffff"));
    }
  }

  template <std::size_t N>
  void check_keys(const std::vector<Key<N>>& keys, Channel c, std::size_t array_at,
                  const std::string& path) {
    const std::size_t rs = channel_record_size(c);
    const std::string name(channel_name(c));
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const std::string kpath = path + "/" + indexed(name, k);
      const std::size_t key_at = array_at == 0 ? 0 : array_at + rs * k;
      if (keys[k].interpolation > interp::kHermite)  // S§1, S§8.2: every key, the last too
        error("bad-interpolation", key_at, kpath,
              "interpolation_type " + num(keys[k].interpolation) +
                  " is not CONST (0), FULL (1), LINEAR (2) or HERMITE (3)");
      if (k > 0 && keys[k].key <= keys[k - 1].key)  // S§1
        error("keys-not-increasing", key_at == 0 ? 0 : key_at + 4, kpath,
              "key " + num(keys[k].key) + " follows key " + num(keys[k - 1].key));
    }
  }

  void check_channels(const ChannelBlock& b, const std::string& path) {
    const u32 use = b.use_animation_channel;
    const std::size_t off = b.offset;
    // S§2: keyed bit ⇔ key count.
    for (int c = 0; c < kChannelCount; ++c) {
      const auto ch = static_cast<Channel>(c);
      const bool bit = (use & channel_bit(ch)) != 0;
      const std::size_t n = b.key_count(ch);
      const std::string cpath = path + "/" + std::string(channel_name(ch));
      if (bit && n == 0)
        error("channel-count-mismatch", at(off, 4 + 4 * std::size_t(c)), cpath,
              "the " + std::string(channel_name(ch)) + " bit is set but " + kCountField[c] +
                  " is 0; the channel is absent");
      else if (!bit && n > 0)
        error("channel-count-mismatch", at(off, 4 + 4 * std::size_t(c)), cpath,
              std::string(kCountField[c]) + " is " + num(n) + " but the " +
                  std::string(channel_name(ch)) + " bit is clear; the channel is absent");
    }
    check_conflicts(use, off, path);
    // Key arrays in §6.5 order.
    std::size_t p = 148;
    auto arr = [&](const auto& keys, Channel c) {
      check_keys(keys, c, at(off, p), path);
      p += keys.size() * channel_record_size(c);
    };
    arr(b.rotate_axis, Channel::kRotateAxis);
    arr(b.rotate_x, Channel::kRotateX);
    arr(b.rotate_y, Channel::kRotateY);
    arr(b.rotate_z, Channel::kRotateZ);
    arr(b.orientation_xy, Channel::kOrientationXY);
    arr(b.translation, Channel::kTranslation);
    arr(b.unique_scale, Channel::kUniqueScale);
    arr(b.classical_scale, Channel::kClassicalScale);
    for (int k = 0; k < kConstraintCount; ++k) check_slot(b, k, path);
  }

  // §6.2 forbidden combinations, judged on the bits, once per group (S§2, S§8.5). Rotation
  // constraints among themselves are rotation-constraint-conflict (the Scene's).
  void check_conflicts(u32 use, std::size_t off, const std::string& path) {
    auto has = [use](int bit) { return (use >> bit & 1u) != 0; };
    auto bit_name = [](int bit) {
      return bit < 8 ? std::string(channel_name(static_cast<Channel>(bit)))
                     : std::string(constraint_name(static_cast<Constraint>(bit - 8)));
    };
    std::vector<std::string> found;
    {
      std::vector<std::string> reps;
      if (has(0)) reps.emplace_back("RotateAxis");
      if (has(1) || has(2) || has(3)) reps.emplace_back("RotateX/Y/Z");
      if (has(4)) reps.emplace_back("OrientationXY");
      if (reps.size() > 1) {
        std::string s = "more than one rotation representation (";
        for (std::size_t k = 0; k < reps.size(); ++k) s += (k ? ", " : "") + reps[k];
        found.push_back(s + ")");
      }
    }
    if (has(6) && has(7)) found.emplace_back("UniqueScale with ClassicalScale");
    struct Rule {
      int constraint;
      u32 excluded;  // bits of use_animation_channel
    };
    static constexpr Rule kRules[] = {
        {8, 0x1d},     // Orientation: RotateAxis, RotateY, RotateZ, OrientationXY
        {9, 0x17},     // Direction: RotateAxis, RotateX, RotateY, OrientationXY
        {10, 0x1b},    // UpVector: RotateAxis, RotateX, RotateZ, OrientationXY
        {11, 0x17},    // PreferredAxis: RotateAxis, RotateX, RotateY, OrientationXY
        {12, 0x20},    // Position: Translation
        {13, 0x40c0},  // UniqueScaleConstraint: UniqueScale, ClassicalScale, CSC
        {14, 0xc0},    // ClassicalScaleConstraint: UniqueScale, ClassicalScale (USC above)
    };
    for (const Rule& rule : kRules) {
      if (!has(rule.constraint)) continue;
      std::string hit;
      for (int e = 0; e < 15; ++e)
        if ((rule.excluded >> e & 1u) != 0 && has(e))
          hit += (hit.empty() ? "" : ", ") + bit_name(e);
      if (!hit.empty()) found.push_back(bit_name(rule.constraint) + " excludes " + hit);
    }
    if (found.empty()) return;
    std::string message = "use_animation_channel " + hex32(use) + ": ";
    for (std::size_t k = 0; k < found.size(); ++k) message += (k ? "; " : "") + found[k];
    error("channel-conflict", at(off, 0), path, message);
  }

  // S§4.3, S§8.19: constraint bit against its slot.
  void check_slot(const ChannelBlock& b, int k, const std::string& group_path) {
    const auto c = static_cast<Constraint>(k);
    const std::string cname(constraint_name(c));
    const std::string path = group_path + "/" + cname;
    const ConstraintTarget t = b.targets[static_cast<std::size_t>(k)];
    const ExternalRef e = b.external[static_cast<std::size_t>(k)];
    const std::size_t kind_at = at(b.offset, 0x24 + 8 * std::size_t(k));
    const std::size_t index_at = at(b.offset, 0x28 + 8 * std::size_t(k));
    const std::size_t file_at = at(b.offset, 0x5c + 8 * std::size_t(k));
    const std::size_t name_at = at(b.offset, 0x60 + 8 * std::size_t(k));
    const bool bit = (b.use_animation_channel & constraint_bit(c)) != 0;
    if (!bit) {
      if (t.kind != kNone || t.index != kNone || e.file_name_index != kNone ||
          e.name_index != kNone)
        warning("constraint-slot-unused", kind_at, path,
                "slot filled (kind " + hex32(t.kind) + ", index " + hex32(t.index) + ", external " +
                    hex32(e.file_name_index) + "/" + hex32(e.name_index) + ") but the " + cname +
                    " bit is clear; ignored");
      return;
    }
    if (t.kind == kNone && t.index == kNone) {  // external target
      if (e.file_name_index == kNone && e.name_index == kNone) {
        error("constraint-target-missing", kind_at, path,
              "the " + cname +
                  " bit is set but kind, index and both external name indices are 0xffffffff");
      } else if (e.file_name_index == kNone || e.name_index == kNone) {
        error("constraint-target-missing", file_at, path,
              "external target with only its " +
                  std::string(e.file_name_index == kNone ? "Obj name" : "file name") +
                  " index set");
      } else {
        if (e.file_name_index >= external_names_)
          error("constraint-target-out-of-range", file_at, path,
                "external file name index " + num(e.file_name_index) +
                    " is past the end of the ExternalNameList (" + num(external_names_) +
                    " names)");
        if (e.name_index >= external_names_)
          error("constraint-target-out-of-range", name_at, path,
                "external Obj name index " + num(e.name_index) +
                    " is past the end of the ExternalNameList (" + num(external_names_) +
                    " names)");
      }
      return;
    }
    if (t.kind == kNone || t.index == kNone) {
      error("constraint-target-out-of-range", kind_at, path,
            "exactly one of kind " + hex32(t.kind) + " and index " + hex32(t.index) +
                " is 0xffffffff");
      return;
    }
    std::size_t limit = 0;
    const char* list = nullptr;
    switch (t.kind) {
      case tag::kObjList:
        limit = objs_, list = "ObjList";
        break;
      case tag::kChainRootList:
        limit = chain_roots_, list = "ChainRootList";
        break;
      case tag::kJointList:
        limit = joints_, list = "JointList";
        break;
      case tag::kEffectorList:
        limit = effectors_, list = "EffectorList";
        break;
      default:
        break;
    }
    if (!list) {
      error("constraint-target-out-of-range", kind_at, path,
            "target kind " + hex32(t.kind) +
                " is not TAG_OBJ_LIST, TAG_CHAIN_ROOT_LIST, TAG_JOINT_LIST or TAG_EFFECTOR_LIST");
      return;
    }
    if (t.index >= limit)
      error("constraint-target-out-of-range", index_at, path,
            "target index " + num(t.index) + " is past the end of the " + list + " (" + num(limit) +
                (limit == 1 ? " element)" : " elements)"));
  }

  // ---- NameList / ExternalNameList (§10) -------------------------------------------------------
  void check(const Name& n, std::size_t i, const std::string& list_path) {
    check_name(n, i, list_path + "/" + indexed("Name", i), false);
  }

  void check_name(const Name& n, std::size_t i, const std::string& path, bool external) {
    const std::size_t off = n.offset;
    element_head(n.tag, external ? tag::kExternalName : tag::kName,
                 external ? "TAG_EXTERNAL_NAME" : "TAG_NAME", n.index, i,
                 external ? "this_external_name_index" : "this_name_index", off, path);
    const char* size_field = external ? "external_name_size" : "name_size";
    if (n.header_size != 16)
      error("bad-header-size", at(off, 8), path,
            std::string(external ? "external_name_header_size" : "name_header_size") + " is " +
                num(n.header_size) + ", expected 16");
    size_word(n.size_word, element_bytes(n), size_field, at(off, 0x0c), path);
    if (n.text.size() % 4 != 0)
      error("size-mismatch", at(off, 0x0c), path,
            "name text of " + num(n.text.size()) + " bytes is not NUL-padded to a multiple of 4");
    // Characters 0x21..0x7e, then NUL padding only. A warning: the name still works as a key.
    std::size_t k = 0;
    while (k < n.text.size() && n.text[k] != 0) {
      const std::uint8_t ch = n.text[k];
      if (ch < 0x21 || ch > 0x7e) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "0x%02x", ch);
        warning(
            "bad-name", at(off, 16 + k), path,
            std::string("character ") + buf + " at position " + num(k) + " is outside 0x21..0x7e");
        return;
      }
      ++k;
    }
    if (k == 0) {
      warning("bad-name", at(off, 16), path, "the name is empty");
      return;
    }
    for (std::size_t p = k; p < n.text.size(); ++p)
      if (n.text[p] != 0) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "0x%02x", n.text[p]);
        warning("bad-name", at(off, 16 + p), path,
                std::string("padding byte ") + buf + " after the terminating NUL");
        return;
      }
  }

  // ---- ChainRoot / Joint / Effector (§9.3–§9.5) -----------------------------------------------
  template <class Node>
  void ik_arrays(const Node& node, std::size_t fixed, const std::string& path) {
    for (std::size_t k = 0; k < node.obj_index.size(); ++k)
      link(node.obj_index[k], objs_, "ObjList", at(node.offset, fixed + 4 * k), path,
           indexed("obj_index", k));
    external_refs(node.external_objs, at(node.offset, fixed + 4 * node.obj_index.size()), path,
                  "external_obj");
    slack(node.tail.size(), at(node.offset, element_bytes(node) - node.tail.size()), path,
          "after the UserExtensionBlock, inside the element's size");
  }

  void check(const ChainRoot& r, std::size_t i, const std::string& list_path) {
    const std::string path = list_path + "/" + indexed("ChainRoot", i);
    element_head(r.tag, tag::kChainRoot, "TAG_CHAIN_ROOT", r.index, i, "this_chain_root_index",
                 r.offset, path);
    size_word(r.size_word, element_bytes(r), "chain_root_size", at(r.offset, 8), path);
    name_link(r.name_index, at(r.offset, 0x0c), path, "chain_root_name_index");
    link(r.anim_index, anims_, "AnimList", at(r.offset, 0x1c), path, "anim_index");
    link(r.joint_index, joints_, "JointList", at(r.offset, 0x20), path, "joint_index");
    ik_arrays(r, 44, path);
  }

  void check(const Joint& j, std::size_t i, const std::string& list_path) {
    const std::string path = list_path + "/" + indexed("Joint", i);
    element_head(j.tag, tag::kJoint, "TAG_JOINT", j.index, i, "this_joint_index", j.offset, path);
    size_word(j.size_word, element_bytes(j), "joint_size", at(j.offset, 8), path);
    name_link(j.name_index, at(j.offset, 0x0c), path, "joint_name_index");
    link(j.joint_index, joints_, "JointList", at(j.offset, 0x2c), path, "joint_index");
    link(j.effector_index, effectors_, "EffectorList", at(j.offset, 0x30), path, "effector_index");
    link(j.anim_index, anims_, "AnimList", at(j.offset, 0x34), path, "anim_index");
    ik_arrays(j, 64, path);
  }

  void check(const Effector& e, std::size_t i, const std::string& list_path) {
    const std::string path = list_path + "/" + indexed("Effector", i);
    element_head(e.tag, tag::kEffector, "TAG_EFFECTOR", e.index, i, "this_effector_index", e.offset,
                 path);
    size_word(e.size_word, element_bytes(e), "effector_size", at(e.offset, 8), path);
    name_link(e.name_index, at(e.offset, 0x0c), path, "effector_name_index");
    link(e.anim_index, anims_, "AnimList", at(e.offset, 0x1c), path, "anim_index");
    ik_arrays(e, 40, path);
  }

  const File& f_;
  std::size_t fi_;
  bool niff2_;
  std::size_t objs_, anims_, names_, chain_roots_, joints_, effectors_, external_names_;
  std::vector<Diagnostic> out_;
};

}  // namespace

std::vector<Diagnostic> validate_file(const File& file, std::size_t file_index) {
  return Validator(file, file_index).run();
}

std::string_view severity_name(Diagnostic::Severity severity) {
  return severity == Diagnostic::Severity::kError ? "error" : "warning";
}

std::string to_text(const Diagnostic& d, std::string_view file_name) {
  char offset[24];
  std::snprintf(offset, sizeof offset, "0x%zx", d.offset);
  std::string s(severity_name(d.severity));
  s += ' ';
  s += d.code;
  s += ' ';
  s += file_name;
  s += ':';
  s += offset;
  s += ' ';
  s += d.path;
  s += ": ";
  s += d.message;
  return s;
}

}  // namespace niff2
