// `niff2 info FILE`: a human summary of a file.

#include <cstdio>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "load.hpp"

namespace {

using namespace niff2;

std::string word_hex(u32 w) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", w);
  return buf;
}

// "1 element", "3 elements".
std::string count_of(std::size_t n, const char* noun) {
  return std::to_string(n) + ' ' + noun + (n == 1 ? "" : "s");
}

std::string name_of(const File& file, u32 index) {
  const NameList* names = file.names();
  if (!names || index >= names->elements.size()) return "";
  return names->elements[index].str();
}

std::string rotation_order_name(u32 order) {
  switch (order) {
    case rot_order::kXYZ:
      return "XYZ";
    case rot_order::kXZY:
      return "XZY";
    case rot_order::kYXZ:
      return "YXZ";
    case rot_order::kYZX:
      return "YZX";
    case rot_order::kZXY:
      return "ZXY";
    case rot_order::kZYX:
      return "ZYX";
    default:
      return "invalid " + word_hex(order);
  }
}

std::string anim_type_name(u32 type) {
  switch (type) {
    case 0:
      return "STATIC";
    case 2:
      return "FULL";
    case 3:
      return "KEY";
    case 4:
      return "BILLBOARD_OBJ";
    default:
      return "invalid " + word_hex(type);
  }
}

std::string interpolation_names(const auto& keys) {
  static const char* kNames[] = {"CONST", "FULL", "LINEAR", "HERMITE"};
  bool seen[5] = {};
  for (const auto& k : keys) seen[k.interpolation < 4 ? k.interpolation : 4] = true;
  std::string s;
  for (int i = 0; i < 5; ++i) {
    if (!seen[i]) continue;
    if (!s.empty()) s += ',';
    s += i < 4 ? kNames[i] : "invalid";
  }
  return s;
}

void print_channel(std::string_view name, const auto& keys) {
  if (keys.empty()) return;
  u32 lo = keys.front().key, hi = keys.front().key;
  for (const auto& k : keys) {
    lo = std::min(lo, k.key);
    hi = std::max(hi, k.key);
  }
  std::cout << "      " << name << ": " << count_of(keys.size(), "key") << ", frames " << lo << ".."
            << hi << ", " << interpolation_names(keys) << '\n';
}

std::string target_text(const File& file, const ChannelBlock& b, int slot) {
  const ConstraintTarget& t = b.targets[static_cast<std::size_t>(slot)];
  if (t.kind == kNone && t.index == kNone) {
    const ExternalRef& e = b.external[static_cast<std::size_t>(slot)];
    if (e.file_name_index == kNone && e.name_index == kNone) return "(no target)";
    std::string s = "external";
    if (const auto* ext = file.external_names()) {
      auto text = [ext](u32 i) {
        return i < ext->elements.size() ? ext->elements[i].str() : "#" + std::to_string(i);
      };
      s += " " + text(e.file_name_index) + ":" + text(e.name_index);
    }
    return s;
  }
  return list_name(t.kind) + "[" + std::to_string(t.index) + "]";
}

void print_group(const File& file, const AnimGroup& g, std::size_t i) {
  std::cout << "  AnimGroup[" << i << "]";
  if (const std::string n = name_of(file, g.name_index); !n.empty()) std::cout << " \"" << n << '"';
  std::cout << ": " << anim_type_name(g.anim_type) << ", frame_rate " << g.frame_rate << ", loop "
            << g.loop << ", order " << rotation_order_name(g.rot_order) << ", " << g.records.size()
            << " NIFF1 records\n";
  if (!g.channels) return;
  const ChannelBlock& b = *g.channels;
  std::cout << "    channels " << word_hex(b.use_animation_channel) << '\n';
  print_channel("RotateAxis", b.rotate_axis);
  print_channel("RotateX", b.rotate_x);
  print_channel("RotateY", b.rotate_y);
  print_channel("RotateZ", b.rotate_z);
  print_channel("OrientationXY", b.orientation_xy);
  print_channel("Translation", b.translation);
  print_channel("UniqueScale", b.unique_scale);
  print_channel("ClassicalScale", b.classical_scale);
  for (int slot = 0; slot < kConstraintCount; ++slot) {
    const auto c = static_cast<Constraint>(slot);
    const bool bit = (b.use_animation_channel & constraint_bit(c)) != 0;
    const auto& t = b.targets[static_cast<std::size_t>(slot)];
    const auto& e = b.external[static_cast<std::size_t>(slot)];
    const bool filled =
        t.kind != kNone || t.index != kNone || e.file_name_index != kNone || e.name_index != kNone;
    if (!bit && !filled) continue;
    std::cout << "      " << constraint_name(c) << " -> " << target_text(file, b, slot)
              << (bit ? "" : " (bit clear: unused)") << '\n';
  }
}

void run_info(const std::string& path, int& exit_code) {
  auto loaded = cli::load(path);
  if (!loaded) {
    exit_code = 2;
    return;
  }
  const File& file = loaded->file;
  const u32 v = file.header.version;
  std::cout << "file " << path << '\n'
            << "version " << word_hex(v) << " (maker 0x" << std::hex << (v >> 24) << ", tool 0x"
            << ((v >> 16) & 0xff) << std::dec << ", NIFF " << ((v >> 8) & 0xff) << '.' << std::hex
            << (v & 0xff) << std::dec
            << (!is_known_version(v)     ? ": not a NIFF version niff2 knows (1.0 or 2.0)"
                : file.header.is_niff2() ? ", NIFF2"
                                         : "")
            << ")\n"
            << "size " << count_of(loaded->bytes.size(), "byte") << '\n'
            << "lists " << file.lists.size() << '\n';
  for (const auto& list : file.lists) {
    const std::size_t bytes = written_size(list);
    std::visit(
        [&](const auto& l) {
          using T = std::decay_t<decltype(l)>;
          std::cout << "  " << list_name(list_tag(list));
          if constexpr (std::is_same_v<T, OpaqueList>) {
            // Element count of an opaque list: word 3 of its header when it has one.
            if (l.bytes.size() >= 16) {
              const u32 n = (u32{l.bytes[12]} << 24) | (u32{l.bytes[13]} << 16) |
                            (u32{l.bytes[14]} << 8) | l.bytes[15];
              std::cout << ": " << count_of(n, "element");
            }
            std::cout << " (not decoded)";
          } else if constexpr (std::is_same_v<T, SceneList>) {
            std::cout << ": " << count_of(l.obj_links.size(), "obj") << ", "
                      << count_of(l.cam_links.size(), "cam") << ", "
                      << count_of(l.light_links.size(), "light");
          } else {
            std::cout << ": " << count_of(l.elements.size(), "element");
          }
          std::cout << ", " << count_of(bytes, "byte") << '\n';
        },
        list);
  }
  if (const AnimList* anims = file.anims()) {
    std::cout << "anim groups " << anims->elements.size() << '\n';
    for (std::size_t i = 0; i < anims->elements.size(); ++i)
      print_group(file, anims->elements[i], i);
  }
  exit_code = 0;
}

}  // namespace

void register_info_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("info",
                                 "Summary: version, lists, and per AnimGroup its channels, "
                                 "key counts, key range and constraint slots");
  auto path = std::make_shared<std::string>();
  cmd->add_option("FILE", *path, "NIFF file")->required();
  cmd->callback([path, &exit_code] { run_info(*path, exit_code); });
}
