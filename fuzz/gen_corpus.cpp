// Writes a seed corpus for the NIFF fuzz targets (fuzz_read*, fuzz_scene_eval,
// fuzz_fast_vs_reference) or, with --gltf, for fuzz_import_gltf:
//
//   niff2_gen_corpus <out_dir> [count=20] [first_seed=1]
//   niff2_gen_corpus --gltf <out_dir>
//   niff2_gen_corpus --files <out_dir> [count=8] [first_seed=1]
//   niff2_gen_corpus --compiled <out_dir>
//   niff2_gen_corpus --crowd <out_dir> [count=12] [first_seed=1]
//
// NIFF: valid files from testlib/generate.hpp (minimal NIFF2 and NIFF1, two demo scenes, `count`
// random files for seeds first_seed, first_seed+1, ...) and malformed variants of the demo file
// that each stop the reader at a different check: truncations, bad and huge size words, huge
// counts in a file whose file_size is right (so the reader gets as far as the count).
//
// glTF: small documents made with tests/import/import_gltf_support.hpp, each as .gltf (JSON, buffer
// in a data: URI) and .glb: every sampler interpolation on every TRS path, a hierarchy, key times
// off integer frames, a matrix node, unsupported parts (mesh, skin, camera, morph weights, a
// second animation, extensions), and damaged ones (two parents, a cycle, a bad sampler, an
// external buffer URI, a truncated GLB).
//
// --files: inputs of fuzz_scene_files_vs_reference (scene_files.hpp), each a random scene file
// and one to three random library files whose first Objs are named Ext0, Ext1, Ext2, so that
// the scene's external targets (lib<i>.niff / Ext<j>) resolve; every file has its own key
// range and so its own loop.
//
// --compiled: inputs of fuzz_load_compiled, compiled-clip files (niff2::save_compiled) of small
// scenes in every record form: the minimal NIFF 2.0 and NIFF 1.0 files, a demo scene, a small
// constrained rig (special nodes, an IK chain, record groups), a random file, the LOD rig
// (Layout::lod: its bands, docs/lod.md).
//
// --crowd: inputs of fuzz_crowd_api, valid files only: the minimal NIFF 2.0 and NIFF 1.0 files,
// two demo scenes, `count` random files and a small scene with three levels of detail
// (small_lod_file), so that LOD bands have something to select.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "crowd_rigs.hpp"
#include "generate.hpp"
#include "import_gltf_support.hpp"
#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "samples.hpp"
#include "scene_files.hpp"

namespace {

namespace fs = std::filesystem;
using niff2::u32;
using Bytes = std::vector<std::uint8_t>;

Bytes patched(Bytes b, std::size_t at, u32 v) {
  niff2::content::store_be32(b, at, v);
  return b;
}

// The first n bytes, with file_size saying n (so the reader walks into the cut).
Bytes cut(const Bytes& b, std::size_t n) {
  Bytes c(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
  niff2::content::store_be32(c, 4, static_cast<u32>(n));
  return c;
}

// A random file whose first three Objs are named Ext0, Ext1, Ext2 (generate.hpp's external
// target names).
niff2::File library_file(std::uint64_t seed) {
  niff2::File file = niff2::content::make_random_file(seed);
  auto* objs = file.find<niff2::ObjList>();
  auto* names = file.find<niff2::NameList>();
  if (!objs || !names) return file;
  for (std::size_t i = 0; i < objs->elements.size() && i < 3; ++i) {
    niff2::Name name;
    name.set("Ext" + std::to_string(i));
    objs->elements[i].name_index = static_cast<u32>(names->elements.size());
    names->elements.push_back(std::move(name));
  }
  niff2::finalize_sizes(file);
  return file;
}

// A small scene with levels of detail for fuzz_crowd_api (docs/lod.md): a root, a switch Obj
// with three LOD children at 10, 40 and 100 (chains of three, two and one Objs), a prop
// constrained to the first chain's end, every Obj with dense HERMITE channels
// (crowd_rigs::add_dense_channels), four keys over 24 frames.
niff2::File small_lod_file() {
  niff2::crowd_rigs::RigRng rng(7);
  niff2::content::ModelBuilder b;
  auto animated = [&](niff2::content::ObjBuilder o) {
    auto g = b.group();
    niff2::crowd_rigs::add_dense_channels(g, rng, 4, 24, {0.0f, 0.3f, 0.0f});
    o.anim(g);
    return o;
  };
  const auto root = animated(b.obj("root"));
  auto sw = animated(b.obj("switch"));
  sw.parent(root);
  auto chain = [&](std::size_t n) {
    const niff2::u32 first = animated(b.obj()).parent(sw);
    niff2::u32 last = first;
    for (std::size_t i = 1; i < n; ++i) last = animated(b.obj()).parent(last);
    return std::pair(first, last);
  };
  const auto lod0 = chain(3), lod1 = chain(2), lod2 = chain(1);
  sw.lod(lod0.first, 10).lod(lod1.first, 40).lod(lod2.first, 100);
  auto g = b.group();
  g.constraint(niff2::Constraint::kPosition, niff2::NodeList::kObj, lod0.second);
  g.rotate_y(0.5f);
  b.obj("prop").anim(g).parent(root);
  return b.build();
}

// The glTF seeds; `emit(name, bytes)` is called twice per document (.gltf and .glb).
template <class Emit>
void gltf_seeds(Emit&& emit) {
  using niff2::gltf_test::GltfDoc;
  using niff2::gltf_test::json;
  using niff2::gltf_test::quat;
  auto both = [&](const std::string& name, const GltfDoc& d) {
    const std::string t = d.text();
    emit(name + ".gltf", Bytes(t.begin(), t.end()));
    emit(name + ".glb", d.glb());
  };
  const float kHalfPi = 1.5707964f;
  {
    GltfDoc d;
    d.node("Lonely", {1, 2, 3});
    both("rest_pose_one_node", d);
  }
  {  // every interpolation on every path, a three-level hierarchy
    GltfDoc d;
    const int root = d.node("Root", {0, 1, 0});
    const int arm = d.node("Arm", {1, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}, root);
    const int hand = d.node("Hand", {0.5, 0, 0}, {0, 0, 0, 1}, {2, 1, 1}, arm);
    d.animate(root, "translation", {"LINEAR", {0, 0.5f, 1}, {0, 0, 0, 1, 0, 0, 1, 1, 0}, 3});
    const auto q1 = quat(0, 0, 1, kHalfPi), q2 = quat(1, 0, 0, 3.0f);
    d.animate(arm, "rotation",
              {"LINEAR",
               {0, 1, 2},
               {0, 0, 0, 1, q1[0], q1[1], q1[2], q1[3], q2[0], q2[1], q2[2], q2[3]},
               4});
    d.animate(hand, "scale", {"STEP", {0, 0.4f, 1.3f}, {1, 1, 1, 2, 2, 2, 0.5f, 1, 3}, 3});
    both("hierarchy_linear_step", d);
  }
  {
    GltfDoc d;
    const int root = d.node("Root");
    const int arm = d.node("Arm", {1, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}, root);
    d.animate(arm, "rotation",
              {"CUBICSPLINE",
               {0, 1},
               {0, 0, 0,    0, 0, 0,          0, 1,          0, 0, 0.3f, 0,  //
                0, 0, 0.2f, 0, 0, 0.7071068f, 0, 0.7071068f, 0, 0, 0,    0},
               4});
    d.animate(root, "translation",
              {"CUBICSPLINE",
               {0, 0.7f, 2},
               {0, 0, 0, 0, 0, 0, 1,  0, 0,  //
                1, 1, 0, 2, 0, 1, -1, 0, 0,  //
                0, 0, 0, 3, 3, 3, 0,  0, 0},
               3});
    d.animate(root, "scale",
              {"CUBICSPLINE",
               {0, 1},
               {0, 0, 0, 1, 1, 1, 1, 0, 0,  //
                0, 1, 0, 2, 2, 1, 0, 0, 0},
               3});
    both("cubicspline_split_tangents", d);
  }
  {  // key times off integer frames, a long slow rotation, a node matrix
    GltfDoc d;
    const int a = d.node("Spinner", {0, 0, 0}, niff2::gltf_test::quat_d(0, 1, 0, 0.5));
    const int m = d.node("Matrix");
    d.doc()["nodes"][static_cast<std::size_t>(m)]["matrix"] = {0, 1, 0, 0, -2, 0, 0, 0,
                                                               0, 0, 1, 0, 4,  5, 6, 1};
    const auto q1 = quat(0, 1, 0, 3.1f), q2 = quat(0.6f, 0.8f, 0, 6.0f);
    d.animate(a, "rotation",
              {"LINEAR",
               {0.01f, 0.517f, 3.3f},
               {0, 0, 0, 1, q1[0], q1[1], q1[2], q1[3], q2[0], q2[1], q2[2], q2[3]},
               4});
    d.animate(m, "translation", {"LINEAR", {0, 1}, {4, 5, 6, 4, 5, 7}, 3});
    both("off_frame_times_matrix_node", d);
  }
  {  // what NIFF cannot hold
    GltfDoc d;
    const int hips = d.node("Hips");
    const int spine = d.node("Spine", {0, 1, 0}, {0, 0, 0, 1}, {1, 1, 1}, hips);
    const int cam = d.node("Camera", {0, 0, 5});
    d.doc()["skins"] = json::array({json{{"name", "Rig"}, {"joints", {hips, spine}}}});
    d.doc()["cameras"] = json::array(
        {json{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}});
    d.doc()["nodes"][static_cast<std::size_t>(cam)]["camera"] = 0;
    d.doc()["extensionsUsed"] = {"KHR_lights_punctual"};
    d.animate(spine, "rotation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0.7071068f, 0, 0.7071068f}, 4});
    d.animate(hips, "weights", {"LINEAR", {0, 1}, {0, 1, 0, 1, 0, 0}, 3});
    d.doc()["animations"].push_back(
        {{"name", "Run"}, {"channels", json::array()}, {"samplers", json::array()}});
    d.node("Name with spaces/and:odd\u00e9chars");
    both("unsupported_parts", d);
  }
  {
    GltfDoc d;
    const int a = d.node("A");
    const int b = d.node("B");
    d.node("C", {0, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}, a);
    d.doc()["nodes"][static_cast<std::size_t>(b)]["children"] = {2};
    both("bad_two_parents", d);
  }
  {
    GltfDoc d;
    d.node("A");
    d.doc()["nodes"][0]["children"] = {0};
    both("bad_cycle", d);
  }
  {
    GltfDoc d;
    const int a = d.node("A", {1, 0, 0});
    d.animate(a, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 1, 1}, 3});
    d.animate(a, "rotation", {"LINEAR", {1, 0}, {0, 0, 0, 1, 0, 0, 0, 1}, 4});  // times decrease
    d.animate(a, "scale", {"LINEAR", {0, 1}, {1, 1, 1}, 3});                    // too few values
    d.doc()["animations"][0]["channels"].push_back({{"sampler", 7}, {"target", {{"node", 0}}}});
    both("bad_samplers", d);
  }
  {  // an external buffer: import_memory must refuse it without opening a file
    GltfDoc d;
    const int a = d.node("A");
    d.animate(a, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 1, 1}, 3});
    json doc = json::parse(d.text());
    doc["buffers"][0]["uri"] = "external.bin";
    const std::string t = doc.dump();
    emit("bad_external_buffer.gltf", Bytes(t.begin(), t.end()));
    const Bytes glb = d.glb();
    emit("bad_truncated.glb",
         Bytes(glb.begin(), glb.begin() + static_cast<std::ptrdiff_t>(glb.size() / 2)));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--gltf") {
    const fs::path dir(argv[2]);
    std::error_code ec;
    fs::create_directories(dir, ec);
    std::size_t written = 0, total = 0;
    bool ok = true;
    gltf_seeds([&](const std::string& name, const Bytes& bytes) {
      if (!niff2::testlib::write_bytes(dir / name, bytes)) {
        std::fprintf(stderr, "gen_corpus: cannot write %s\n", (dir / name).c_str());
        ok = false;
        return;
      }
      ++written;
      total += bytes.size();
    });
    std::printf("wrote %zu files, %zu bytes, to %s\n", written, total, dir.c_str());
    return ok ? 0 : 1;
  }
  if (argc >= 3 && argc <= 5 && std::string(argv[1]) == "--files") {
    const fs::path dir(argv[2]);
    const unsigned long count = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 8;
    const std::uint64_t first_seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
    std::error_code ec;
    fs::create_directories(dir, ec);
    bool ok = true;
    std::size_t total = 0;
    for (std::uint64_t seed = first_seed; seed < first_seed + count; ++seed) {
      std::vector<Bytes> files = {niff2::write_file(niff2::content::make_random_file(seed))};
      for (std::uint64_t lib = 0; lib < 1 + seed % 3; ++lib)
        files.push_back(niff2::write_file(library_file(1000 + 10 * seed + lib)));
      const Bytes joined = niff2::fuzz::join_files(files);
      const fs::path path = dir / ("random_" + std::to_string(seed) + ".niffs");
      if (!niff2::testlib::write_bytes(path, joined)) {
        std::fprintf(stderr, "gen_corpus: cannot write %s\n", path.c_str());
        ok = false;
      }
      total += joined.size();
    }
    std::printf("wrote %lu files, %zu bytes, to %s\n", count, total, dir.c_str());
    return ok ? 0 : 1;
  }
  if (argc == 3 && std::string(argv[1]) == "--compiled") {
    const fs::path dir(argv[2]);
    std::error_code ec;
    fs::create_directories(dir, ec);
    bool ok = true;
    std::size_t written = 0, total = 0;
    using namespace niff2::content;
    const std::pair<const char*, niff2::File> scenes[] = {
        {"minimal_niff2", make_minimal_niff2()},
        {"minimal_niff1", make_minimal_niff1()},
        {"demo", make_demo_file(3, 4)},
        {"rig", niff2::crowd_rigs::make_constrained_rig(2, 4, 24)},
        {"lod", niff2::crowd_rigs::make_lod_rig(2, 4, 24)},  // Layout::lod (docs/lod.md)
        {"random_3", make_random_file(3)},
    };
    const std::pair<const char*, niff2::RecordForm> forms[] = {
        {"cubic", niff2::RecordForm::kCubic},
        {"keys", niff2::RecordForm::kKeys},
        {"quantised", niff2::RecordForm::kQuantisedKeys}};
    for (const auto& [scene_name, file] : scenes)
      for (const auto& [form_name, form] : forms) {
        const niff2::Scene scene(file, std::string(scene_name) + ".niff");
        const Bytes bytes = niff2::save_compiled(*niff2::compile(scene, {form}));
        const fs::path path = dir / (std::string(scene_name) + "_" + form_name + ".niffc");
        if (!niff2::testlib::write_bytes(path, bytes)) {
          std::fprintf(stderr, "gen_corpus: cannot write %s\n", path.c_str());
          ok = false;
        }
        ++written;
        total += bytes.size();
      }
    std::printf("wrote %zu files, %zu bytes, to %s\n", written, total, dir.c_str());
    return ok ? 0 : 1;
  }
  if (argc >= 3 && argc <= 5 && std::string(argv[1]) == "--crowd") {
    const fs::path dir(argv[2]);
    const unsigned long count = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 12;
    const std::uint64_t first_seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
    std::error_code ec;
    fs::create_directories(dir, ec);
    using namespace niff2::content;
    std::vector<std::pair<std::string, niff2::File>> files;
    files.emplace_back("minimal_niff2.niff", make_minimal_niff2());
    files.emplace_back("minimal_niff1.nif", make_minimal_niff1());
    files.emplace_back("demo.niff", make_demo_file());
    files.emplace_back("demo_8objs.niff", make_demo_file(8, 6));
    for (std::uint64_t seed = first_seed; seed < first_seed + count; ++seed)
      files.emplace_back("random_" + std::to_string(seed) + ".niff", make_random_file(seed));
    files.emplace_back("lod.niff", small_lod_file());
    bool ok = true;
    std::size_t total = 0;
    for (const auto& [name, file] : files) {
      const Bytes bytes = niff2::write_file(file);
      if (!niff2::testlib::write_bytes(dir / name, bytes)) {
        std::fprintf(stderr, "gen_corpus: cannot write %s\n", (dir / name).c_str());
        ok = false;
      }
      total += bytes.size();
    }
    std::printf("wrote %zu files, %zu bytes, to %s\n", files.size(), total, dir.c_str());
    return ok ? 0 : 1;
  }
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr,
                 "usage: %s <out_dir> [count=20] [first_seed=1]\n       %s --gltf <out_dir>\n",
                 argv[0], argv[0]);
    return 2;
  }
  const fs::path dir(argv[1]);
  const unsigned long count = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 20;
  const std::uint64_t first_seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
  std::error_code ec;
  fs::create_directories(dir, ec);

  std::size_t written = 0, total = 0;
  bool ok = true;
  auto emit = [&](const std::string& name, const Bytes& bytes) {
    if (!niff2::testlib::write_bytes(dir / name, bytes)) {
      std::fprintf(stderr, "gen_corpus: cannot write %s\n", (dir / name).c_str());
      ok = false;
      return;
    }
    ++written;
    total += bytes.size();
  };

  using namespace niff2::content;
  emit("minimal_niff2.niff", niff2::write_file(make_minimal_niff2()));
  emit("minimal_niff1.nif", niff2::write_file(make_minimal_niff1()));
  emit("demo_1obj_1key.niff", niff2::write_file(make_demo_file(1, 1)));
  const Bytes demo = niff2::write_file(make_demo_file());
  emit("demo.niff", demo);
  for (unsigned long i = 0; i < count; ++i) {
    const std::uint64_t seed = first_seed + i;
    emit("random_" + std::to_string(seed) + ".niff", niff2::write_file(make_random_file(seed)));
  }

  // Locate the structures of the demo file through the reader's offsets.
  const auto model = niff2::read_file(demo);
  if (!model) {
    std::fprintf(stderr, "gen_corpus: the demo file does not read: %s\n",
                 model.error().message.c_str());
    return 1;
  }
  const niff2::File& f = *model;
  const std::size_t obj_list = f.objs()->frame.offset;
  const std::size_t obj0 = f.objs()->elements[0].offset;
  const std::size_t anim_list = f.anims()->frame.offset;
  const std::size_t group0 = f.anims()->elements[0].offset;
  const std::size_t channels0 = f.anims()->elements[0].channels->offset;
  const std::size_t name_list = f.names()->frame.offset;

  emit("bad_truncated_in_header.niff", cut(demo, 60));
  emit("bad_truncated_in_anim_group.niff", cut(demo, group0 + 100));
  emit("bad_truncated_file_size_kept.niff", Bytes(demo.begin(), demo.end() - 4));
  emit("bad_not_niff_header_tag.niff", patched(demo, 8, 1));
  emit("bad_header_size_99.niff", patched(demo, 12, 99));
  emit("bad_obj_list_size_unaligned.niff", patched(demo, obj_list + 8, 26));
  emit("bad_obj_list_size_huge.niff", patched(demo, obj_list + 8, 0x7ffffffc));
  emit("bad_obj_list_count_huge.niff", patched(demo, obj_list + 12, 0x40000000));
  emit("bad_obj_child_num_huge.niff", patched(demo, obj0 + 0x38, 0xffffffff));
  emit("bad_anim_element_size_unaligned.niff", patched(demo, anim_list + 24, 0x102));
  emit("bad_anim_num_huge.niff", patched(demo, group0 + 0x1c, 0xffffffff));
  emit("bad_rotate_x_num_huge.niff", patched(demo, channels0 + 8, 0xffffffff));
  emit("bad_name_size_huge.niff", patched(demo, name_list + 24, 0x7ffffffc));
  // Accepted quirk: a 196-byte anim_group_header_size word (SEMANTICS §8.25).
  emit("quirk_anim_group_header_196.niff", patched(demo, group0 + 8, 196));

  std::printf("wrote %zu files, %zu bytes, to %s\n", written, total, dir.c_str());
  return ok ? 0 : 1;
}
