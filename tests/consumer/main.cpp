// A program that uses niff2 the way a game engine does: through the public headers and the
// niff2::engine target only (no engine/ internals, no xsimd, no TBB, no -m flag).
//
// It builds a two-Obj model in code, writes it to NIFF bytes, reads the bytes back, validates
// them, builds a Scene and evaluates frame 5 with the reference evaluator. The root slides from
// (0, 0, 0) at frame 0 to (10, 20, 30) at frame 10 (linear keys) and is turned 90° about z; the
// child sits at (0, 1, 0) in the root's frame, so at frame 5 the root is at (5, 10, 15) and the
// child at (5 − 1, 10, 15) = (4, 10, 15). .ci/run checks the printed lines.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string_view>
#include <vector>

#include "niff2/io.hpp"
#include "niff2/isa.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"

namespace {

niff2::Name make_name(niff2::u32 index, std::string_view text) {
  niff2::Name n;
  n.index = index;
  n.set(text);
  return n;
}

niff2::Vec3Key vec3_key(niff2::u32 frame, float x, float y, float z, niff2::u32 interpolation) {
  niff2::Vec3Key k;
  k.interpolation = interpolation;
  k.key = frame;
  k.value = {x, y, z};
  return k;
}

niff2::File make_model() {
  using namespace niff2;
  File file;
  file.header.niff2_list_num_byte = std::array<u32, kNiff2ListCount>{};

  SceneList scene;
  scene.niff2 = SceneNiff2{};
  scene.obj_links = {0};

  ObjList objs;
  Obj root;
  root.index = 0;
  root.name_index = 0;
  root.anim_link = 0;
  root.child_links = {1};
  root.niff2 = ObjNiff2{};
  Obj child;
  child.index = 1;
  child.name_index = 1;
  child.anim_link = 1;
  child.parent_link = 0;
  child.niff2 = ObjNiff2{};
  objs.elements = {root, child};

  AnimList anims;
  AnimGroup slide;
  slide.index = 0;
  slide.channels = ChannelBlock{};
  slide.channels->translation = {vec3_key(0, 0, 0, 0, interp::kLinear),
                                 vec3_key(10, 10, 20, 30, interp::kLinear)};
  AngleKey quarter_turn;
  quarter_turn.interpolation = interp::kConst;
  quarter_turn.value = {static_cast<float>(std::numbers::pi / 2)};
  slide.channels->rotate_z = {quarter_turn};
  slide.channels->use_animation_channel =
      channel_bit(Channel::kTranslation) | channel_bit(Channel::kRotateZ);
  AnimGroup offset;
  offset.index = 1;
  offset.channels = ChannelBlock{};
  offset.channels->translation = {vec3_key(0, 0, 1, 0, interp::kConst)};
  offset.channels->use_animation_channel = channel_bit(Channel::kTranslation);
  anims.elements = {slide, offset};

  NameList names;
  names.elements = {make_name(0, "root"), make_name(1, "child")};

  file.lists.emplace_back(std::move(scene));
  file.lists.emplace_back(std::move(objs));
  file.lists.emplace_back(std::move(anims));
  file.lists.emplace_back(std::move(names));
  finalize_sizes(file);
  return file;
}

double tidy(double v) {  // 3 decimals, and no "-0.000"
  return std::round(v * 1000.0) / 1000.0 + 0.0;
}

}  // namespace

int main() {
  const niff2::File model = make_model();
  const std::vector<std::uint8_t> bytes = niff2::write_file(model);
  auto read = niff2::read_file(bytes);
  if (!read) {
    std::printf("read failed: %s at %zu: %s\n", read.error().code.c_str(), read.error().offset,
                read.error().message.c_str());
    return 1;
  }
  const niff2::File& file = *read;
  const bool same = niff2::write_file(file) == bytes;
  std::printf("niff2 consumer: wrote %zu bytes, read back, rewrite identical: %s\n", bytes.size(),
              same ? "yes" : "no");

  const std::vector<niff2::Diagnostic> format = niff2::validate_file(file);
  for (const niff2::Diagnostic& d : format)
    std::printf("  %s\n", niff2::to_text(d, "model").c_str());
  const niff2::Scene scene(file, "model.niff");
  for (const niff2::Diagnostic& d : scene.diagnostics())
    std::printf("  %s\n", niff2::to_text(d, "model").c_str());
  std::printf("validate: %zu format diagnostics, %zu scene diagnostics, %zu nodes\n", format.size(),
              scene.diagnostics().size(), scene.nodes().size());

  const std::vector<niff2::reference::NodePose> pose = niff2::reference::evaluate(scene, 5.0);
  for (niff2::NodeId id = 0; id < pose.size(); ++id) {
    const auto& p = pose[id].position;
    std::printf("frame 5: %s at %g %g %g\n", scene.node(id).name.c_str(), tidy(p[0]), tidy(p[1]),
                tidy(p[2]));
  }
  std::printf("kernels: %s\n", std::string(niff2::active_isa_name()).c_str());
  return same && format.empty() && scene.diagnostics().empty() ? 0 : 1;
}
