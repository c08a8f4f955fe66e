// The structure checks of the format validator (validator.hpp): header and list framing, tags,
// this_*_index words, size words against the layout sizes (layout.hpp, the writer's), slack,
// NintendoExtensionBlocks, names (niff2-anim-format.md §2, §9, §10; S§8.24).

#include <algorithm>
#include <array>
#include <cstdio>
#include <type_traits>
#include <variant>

#include "format/byte_io.hpp"
#include "format/layout.hpp"
#include "format/validator.hpp"

namespace niff2::format {
namespace {

int physical_rank(u32 list_tag_word) {
  for (std::size_t i = 0; i < kListTagPhysicalOrder.size(); ++i)
    if (kListTagPhysicalOrder[i] == list_tag_word) return static_cast<int>(i);
  return -1;
}

// "Obj" for ObjList, "Color" for ColorList: the element name in paths.
std::string element_name(u32 list_tag_word) {
  if (list_tag_word == tag::kExternalNameList) return "ExternalName";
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

}  // namespace

// Every list in file order; only the first list of each tag is checked element by element (the
// reader keeps a second one opaque).
void Validator::check_lists() {
  bool seen[64] = {};
  for (const List& list : file_.lists) {
    const u32 t = list_tag(list);
    const bool first = physical_rank(t) >= 0 && !seen[(t >> 16) & 0x3f];
    if (physical_rank(t) >= 0) seen[(t >> 16) & 0x3f] = true;
    std::visit([&](const auto& l) { check_list(l, first); }, list);
  }
}

// §2.1: header tag, NIFF2 block, slack.
void Validator::check_header() {
  const FileHeader& h = file_.header;
  const std::string path = "FileHeader";
  if (!is_known_version(h.version))
    warning("unknown-version", 0, path,
            "version " + hex_word(h.version) + " is NIFF " + hex_word(h.version).substr(6, 2) +
                "." + hex_word(h.version).substr(8, 2) +
                ", neither 1.00 nor 2.00; read with the NIFF 1.0 layout unless it says 2.xx");
  if (h.header_tag != tag::kFileHeader)
    error("bad-tag", 8, path,
          "header_tag is " + hex_word(h.header_tag) + ", expected TAG_HEADER 0");
  const std::size_t neb = file_header_nintendo_block_bytes(h);
  if (niff2_ && !h.niff2_list_num_byte) {
    error("bad-header-size", 0x5c, path,
          "version " + hex_word(h.version) +
              " is NIFF 2.0 but the FileHeader NintendoExtensionBlock is " + decimal(neb) +
              " bytes; its nine *_num_byte words need 36");
  } else if (h.niff2_list_num_byte) {
    slack(h.neb_extra.size(), 0x64 + 36, path,
          "after the NIFF 2.0 words of the FileHeader NintendoExtensionBlock");
  } else {
    slack(h.neb_extra.size(), 0x64, path, "in the FileHeader NintendoExtensionBlock");
  }
  slack(h.tail.size(), 100 + neb + h.ueb.size(), path,
        "between the FileHeader's blocks and file_header_num_byte " +
            decimal(100 + neb + h.ueb.size() + h.tail.size()));
}

// §2.2: list tags, physical order, duplicates; §2.1: *_num_byte against each list.
void Validator::check_list_sequence() {
  int max_rank = -1;
  std::string max_name;
  bool seen[64] = {};
  for (const List& list : file_.lists) {
    const u32 t = list_tag(list);
    const std::size_t off = list_offset(list);
    const int rank = physical_rank(t);
    if (rank < 0) {
      error("bad-tag", off, list_name(t), "list tag " + hex_word(t) + " is not a NIFF list");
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
  const FileHeader& h = file_.header;
  for (std::size_t i = 0; i < kListCount; ++i) {
    const u32 t = kListTagByHeaderField[i];
    const List* present = nullptr;
    for (const List& l : file_.lists)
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
              std::string(kNumByteField[i]) + " is " + decimal(declared) + ", the " + list_name(t) +
                  " is " + decimal(actual) + " bytes");
    } else if (declared != 0) {
      error("list-size-mismatch", field_off, "FileHeader",
            std::string(kNumByteField[i]) + " is " + decimal(declared) + " but the file has no " +
                list_name(t));
    }
  }
}
// ---- opaque lists: the header words, from the bytes (§2.3, S§8.24) --------------------------
void Validator::check_list(const OpaqueList& l, bool /*first*/) {
  // An unknown tag is reported as bad-tag (layout unknown); a second SceneList as
  // duplicate-list (its header is not the common one).
  if (physical_rank(l.tag) < 0 || l.tag == tag::kSceneList) return;
  const std::string path = list_name(l.tag);
  const Bytes& b = l.bytes;
  const bool two_counts = l.tag == tag::kColorList || l.tag == tag::kVectorList;
  const std::size_t base = two_counts ? 28 : 24;
  if (b.size() < base) {
    error("bad-header-size", field_offset(l.offset, 0), path,
          two_counts
              ? path + " of " + decimal(b.size()) + " bytes; an empty " + path +
                    " is 28 bytes (tag, 28, 28, 0, 0, 0, 0): it has two counts"
              : path + " of " + decimal(b.size()) + " bytes cannot hold the 24-byte list header");
    return;
  }
  auto word = [&b](std::size_t i) { return load_be32(b.data() + 4 * i); };
  if (word(0) != l.tag)
    error("bad-tag", field_offset(l.offset, 0), path,
          "list tag word " + hex_word(word(0)) + " differs from " + hex_word(l.tag));
  if (word(2) != b.size())
    error(
        "size-mismatch", field_offset(l.offset, 8), path,
        "list_size is " + decimal(word(2)) + ", the list occupies " + decimal(b.size()) + " bytes");
  const std::uint64_t n1 = word(3), n2 = two_counts ? word(4) : 0, n = n1 + n2;
  const std::uint64_t neb = word(two_counts ? 5 : 4), ueb = word(two_counts ? 6 : 5);
  const std::uint64_t header = base + 4 * n;
  if (word(1) != header)
    error("bad-header-size", field_offset(l.offset, 4), path,
          "list_header_size is " + decimal(word(1)) +
              (two_counts ? ", 28 + 4·(" + decimal(n1) + " + " + decimal(n2) + ") = "
                          : ", 24 + 4·" + decimal(n) + " = ") +
              decimal(header));
  if (header > b.size()) {
    error("size-mismatch", field_offset(l.offset, 12), path,
          decimal(n) + " elements need a " + decimal(header) + "-byte header; the list has " +
              decimal(b.size()) + " bytes");
    return;
  }
  std::uint64_t elements = 0;
  for (std::uint64_t i = 0; i < n; ++i) elements += load_be32(b.data() + base + 4 * i);
  const std::uint64_t trailer = b.size() - std::min<std::uint64_t>(b.size(), header + elements);
  if (header + elements > b.size() || neb + ueb != trailer)
    error("size-mismatch", field_offset(l.offset, two_counts ? 0x14 : 0x10), path,
          "nintendo_extension_block_size " + decimal(neb) + " + user_extension_block_size " +
              decimal(ueb) + " = " + decimal(neb + ueb) + " bytes, but the " + decimal(b.size()) +
              "-byte list has " +
              (header + elements > b.size()
                   ? "elements of " + decimal(elements) + " bytes after its " + decimal(header) +
                         "-byte header, past its end"
                   : decimal(trailer) + " bytes after its last element"));
  // Elements: tag and this_*_index (ColorList/VectorList number each of their two kinds).
  const std::string ename = element_name(l.tag);
  std::uint64_t pos = header;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t size = load_be32(b.data() + base + 4 * i);
    if (size < 8 || pos + size > b.size()) break;
    const std::string epath = path + "/" + indexed(ename, i);
    const u32 etag = load_be32(b.data() + pos), eindex = load_be32(b.data() + pos + 4);
    const bool second_kind = two_counts && i >= n1;
    bool tag_ok;
    if (two_counts) {
      tag_ok = etag == (l.tag | (second_kind ? 0x200u : 0x100u));
    } else {
      tag_ok =
          (etag & 0xffff0000u) == l.tag && (etag & 0xffffu) >= 0x100 && (etag & 0xffffu) <= 0x1ff;
    }
    if (!tag_ok)
      error("bad-tag", field_offset(l.offset, pos), epath,
            "element tag " + hex_word(etag) + " does not belong to the " + path);
    const std::uint64_t want = second_kind ? i - n1 : i;
    if (eindex != want)
      error("index-mismatch", field_offset(l.offset, pos + 4), epath,
            "element index is " + decimal(eindex) + " at position " + decimal(want));
    pos += size;
  }
}
// ---- SceneList (§9.2) -----------------------------------------------------------------------
void Validator::check_list(const SceneList& s, bool first) {
  if (!first) return;
  const std::string path = "SceneList";
  if (s.header_size != kSceneListHeaderBytes)
    error("bad-header-size", field_offset(s.offset, 4), path,
          "scene_header_size is " + decimal(s.header_size) + ", expected 44");
  check_scene_links(s, path);
  const std::size_t neb_at = kSceneListHeaderBytes + scene_link_bytes(s);
  const std::size_t decoded = scene_nintendo_block_bytes(s) - s.neb_extra.size();
  extension_block("SceneList", s.niff2.has_value(), kSceneNiff2Bytes, s.neb_extra.size(),
                  field_offset(s.offset, 0x24), field_offset(s.offset, neb_at + decoded), path);
  slack(s.tail.size(),
        field_offset(s.offset, neb_at + scene_nintendo_block_bytes(s) + s.ueb.size()), path,
        "after the SceneList's UserExtensionBlock");
}

// An element's NintendoExtensionBlock: a NIFF 2.0 file needs at least `minimum` bytes when
// the block is there at all; bytes beyond what is decoded are slack.
void Validator::extension_block(const std::string& what, bool decoded, std::size_t minimum,
                                std::size_t extra, std::size_t size_word_offset,
                                std::size_t extra_offset, const std::string& path) {
  if (extra == 0) return;
  if (!decoded && niff2_ && extra < minimum) {
    error("bad-block-size", size_word_offset, path,
          what + " NintendoExtensionBlock of " + decimal(extra) +
              " bytes is too short for its NIFF 2.0 fields (" + decimal(minimum) + " bytes)");
    return;
  }
  slack(extra, extra_offset, path,
        decoded ? "after the NIFF 2.0 fields of the " + what + " NintendoExtensionBlock"
                : "in the " + what + " NintendoExtensionBlock");
}
// ---- element lists (§2.3) -------------------------------------------------------------------
template <class E>
void Validator::check_frame(const ElementList<E>& l, const std::string& path) {
  const std::size_t n = l.elements.size();
  if (l.frame.header_size != 24 + 4 * n)
    error("bad-header-size", field_offset(l.frame.offset, 4), path,
          "list_header_size is " + decimal(l.frame.header_size) + ", 24 + 4·" + decimal(n) + " = " +
              decimal(24 + 4 * n));
  const std::uint64_t declared = std::uint64_t{l.frame.neb_size} + l.frame.ueb_size;
  if (declared != l.frame.trailer.size())
    error("size-mismatch", field_offset(l.frame.offset, 0x10), path,
          "nintendo_extension_block_size " + decimal(l.frame.neb_size) +
              " + user_extension_block_size " + decimal(l.frame.ueb_size) + " = " +
              decimal(declared) + " bytes, but " + decimal(l.frame.trailer.size()) +
              " bytes follow the last element");
}

template <class E>
void Validator::check_list(const ElementList<E>& l, bool first) {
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

void Validator::check_list(const ExternalNameList& l, bool first) {
  if (!first) return;
  check_frame(l, "ExternalNameList");
  for (std::size_t i = 0; i < l.elements.size(); ++i)
    check_name(l.elements[i], i, "ExternalNameList/" + indexed("ExternalName", i), true);
}
// ---- Obj (§9.1) -----------------------------------------------------------------------------
void Validator::check(const Obj& o, std::size_t i, const std::string& list_path) {
  const std::string path = list_path + "/" + indexed("Obj", i);
  const std::size_t off = o.offset;
  element_head(o.tag, tag::kObj, "TAG_OBJ", o.index, i, "this_obj_index", off, path);
  size_word(o.size_word, element_bytes(o), "obj_size", field_offset(off, 8), path);
  check_obj_links(o, path);
  const std::size_t neb_at = kObjBytes + 8 * o.lods.size() + 4 * o.child_links.size();
  const std::size_t decoded = obj_nintendo_block_bytes(o) - o.neb_extra.size();
  extension_block("Obj", o.niff2.has_value(), kObjNiff2Bytes, o.neb_extra.size(),
                  field_offset(off, 0x50), field_offset(off, neb_at + decoded), path);
  slack(o.tail.size(), field_offset(off, neb_at + obj_nintendo_block_bytes(o) + o.ueb.size()), path,
        "after the Obj's UserExtensionBlock, inside its size");
}

// ---- NameList / ExternalNameList (§10) -------------------------------------------------------
void Validator::check(const Name& n, std::size_t i, const std::string& list_path) {
  check_name(n, i, list_path + "/" + indexed("Name", i), false);
}

void Validator::check_name(const Name& n, std::size_t i, const std::string& path, bool external) {
  const std::size_t off = n.offset;
  element_head(n.tag, external ? tag::kExternalName : tag::kName,
               external ? "TAG_EXTERNAL_NAME" : "TAG_NAME", n.index, i,
               external ? "this_external_name_index" : "this_name_index", off, path);
  const char* size_field = external ? "external_name_size" : "name_size";
  if (n.header_size != 16)
    error("bad-header-size", field_offset(off, 8), path,
          std::string(external ? "external_name_header_size" : "name_header_size") + " is " +
              decimal(n.header_size) + ", expected 16");
  size_word(n.size_word, element_bytes(n), size_field, field_offset(off, 0x0c), path);
  if (n.text.size() % 4 != 0)
    error("size-mismatch", field_offset(off, 0x0c), path,
          "name text of " + decimal(n.text.size()) + " bytes is not NUL-padded to a multiple of 4");
  // Characters 0x21..0x7e, then NUL padding only. A warning: the name still works as a key.
  std::size_t k = 0;
  while (k < n.text.size() && n.text[k] != 0) {
    const std::uint8_t ch = n.text[k];
    if (ch < 0x21 || ch > 0x7e) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "0x%02x", ch);
      warning("bad-name", field_offset(off, 16 + k), path,
              std::string("character ") + buf + " at position " + decimal(k) +
                  " is outside 0x21..0x7e");
      return;
    }
    ++k;
  }
  if (k == 0) {
    warning("bad-name", field_offset(off, 16), path, "the name is empty");
    return;
  }
  for (std::size_t p = k; p < n.text.size(); ++p)
    if (n.text[p] != 0) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "0x%02x", n.text[p]);
      warning("bad-name", field_offset(off, 16 + p), path,
              std::string("padding byte ") + buf + " after the terminating NUL");
      return;
    }
}
// ---- ChainRoot / Joint / Effector (§9.3–§9.5) -----------------------------------------------
void Validator::check(const ChainRoot& r, std::size_t i, const std::string& list_path) {
  const std::string path = list_path + "/" + indexed("ChainRoot", i);
  element_head(r.tag, tag::kChainRoot, "TAG_CHAIN_ROOT", r.index, i, "this_chain_root_index",
               r.offset, path);
  size_word(r.size_word, element_bytes(r), "chain_root_size", field_offset(r.offset, 8), path);
  check_links(r, path);
  node_tail(r, path);
}

void Validator::check(const Joint& j, std::size_t i, const std::string& list_path) {
  const std::string path = list_path + "/" + indexed("Joint", i);
  element_head(j.tag, tag::kJoint, "TAG_JOINT", j.index, i, "this_joint_index", j.offset, path);
  size_word(j.size_word, element_bytes(j), "joint_size", field_offset(j.offset, 8), path);
  check_links(j, path);
  node_tail(j, path);
  check_values(j, path);
}

void Validator::check(const Effector& e, std::size_t i, const std::string& list_path) {
  const std::string path = list_path + "/" + indexed("Effector", i);
  element_head(e.tag, tag::kEffector, "TAG_EFFECTOR", e.index, i, "this_effector_index", e.offset,
               path);
  size_word(e.size_word, element_bytes(e), "effector_size", field_offset(e.offset, 8), path);
  check_links(e, path);
  node_tail(e, path);
}

template <class Node>
void Validator::node_tail(const Node& node, const std::string& path) {
  slack(node.tail.size(), field_offset(node.offset, element_bytes(node) - node.tail.size()), path,
        "after the UserExtensionBlock, inside the element's size");
}

void Validator::slack(std::size_t bytes, std::size_t offset, const std::string& path,
                      const std::string& where) {
  if (bytes == 0) return;
  warning("block-slack", offset, path, decimal(bytes) + " undecoded bytes " + where);
}
void Validator::element_head(u32 tag_word, u32 expected_tag, const char* tag_name, u32 index,
                             std::size_t position, const char* index_field, std::size_t offset,
                             const std::string& path) {
  if (tag_word != expected_tag)
    error("bad-tag", field_offset(offset, 0), path,
          "tag is " + hex_word(tag_word) + ", expected " + tag_name + " " + hex_word(expected_tag));
  if (index != position)
    error("index-mismatch", field_offset(offset, 4), path,
          std::string(index_field) + " is " + decimal(index) + " at position " + decimal(position));
}
void Validator::size_word(u32 word, std::size_t bytes, const char* field, std::size_t offset,
                          const std::string& path) {
  if (word != bytes)
    error("size-mismatch", offset, path,
          std::string(field) + " is " + decimal(word) + ", the element occupies " + decimal(bytes) +
              " bytes");
}

}  // namespace niff2::format
