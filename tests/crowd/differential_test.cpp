// The fast engine against reference::evaluate (SEMANTICS §7: 1e-4·max(1, |value|) per matrix
// entry), under every ISA this CPU runs. The expected values come from the reference evaluator
// only.
//  * EngineDifferential: every sample, all samples as one scene, the demo scene, generated files
//    and the benchmark rigs.
//  * EngineCoverage: hand-built scenes that cover, one by one, every channel, interpolation type,
//    rotation order, channel-presence rule, NIFF 1.0 record type, billboard form, constraint slot
//    and aim pair, IK case, scale mode and an external target, at frames before, on, between and
//    after the keys. Each scene is also checked to be animated (its matrices differ between two
//    frames) or deliberately static, so a comparison of constants cannot pass by accident.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "compile/clip_data.hpp"
#include "crowd_rigs.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"
#include "model_builder.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

using engine_test::differential;
using engine_test::probe_frames;

class EngineDifferential : public ::testing::TestWithParam<engine_test::Variant> {};

TEST_P(EngineDifferential, EverySampleMatchesReference) {
  const auto files = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(files);
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    const auto file = engine_test::load_file(path);
    ASSERT_TRUE(file.has_value());
    const Scene scene(*file, path.string());
    std::vector<double> frames = probe_frames(scene);
    for (double t = 0; t <= clip_range(*file).end; t += 3.7) frames.push_back(t);
    const auto worst = differential(scene, frames, GetParam().isa, GetParam().options());
    EXPECT_LE(worst.excess, 1.0) << worst.where;
  }
}

TEST_P(EngineDifferential, AllSamplesAsOneSceneMatchReference) {
  const auto paths = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(paths);
  std::vector<File> files;
  for (const auto& p : paths) files.push_back(*engine_test::load_file(p));
  std::vector<SceneFile> sf;
  for (std::size_t i = 0; i < files.size(); ++i) sf.push_back({&files[i], paths[i].string()});
  const Scene scene(std::move(sf));
  const auto worst = differential(scene, probe_frames(scene), GetParam().isa, GetParam().options());
  EXPECT_LE(worst.excess, 1.0) << worst.where;
}

TEST_P(EngineDifferential, DemoFileMatchesReference) {
  for (std::size_t objs : {1, 4, 17, 64}) {
    const File file = content::make_demo_file(objs, 7);
    const Scene scene(file, "demo.niff");
    const auto worst =
        differential(scene, probe_frames(scene), GetParam().isa, GetParam().options());
    EXPECT_LE(worst.excess, 1.0) << objs << " objs: " << worst.where;
  }
}

TEST_P(EngineDifferential, RandomFilesMatchReference) {
  for (std::uint64_t seed = 0; seed < 120; ++seed) {
    const File file = content::make_random_file(seed);
    const Scene scene(file, "random.niff");
    const auto worst =
        differential(scene, probe_frames(scene), GetParam().isa, GetParam().options());
    EXPECT_LE(worst.excess, 1.0) << "seed " << seed << ": " << worst.where;
  }
}

// The rigs niff2_bench times against the reference (docs/performance.md): the speed rows only
// mean something if the results agree.
TEST_P(EngineDifferential, BenchmarkRigsMatchReference) {
  for (const auto& [name, file] :
       {std::pair{std::string("plain rig"), crowd_rigs::make_plain_rig(1)},
        std::pair{std::string("plain rig, 2 keys"), crowd_rigs::make_plain_rig(2, 2)},
        std::pair{std::string("constrained rig"), crowd_rigs::make_constrained_rig(3)},
        std::pair{std::string("constrained rig, long clip"),
                  crowd_rigs::make_constrained_rig(4, 32, 2400)}}) {
    const Scene scene(file, name);
    std::vector<double> frames = probe_frames(scene);
    for (double t = 0; t <= clip_range(file).end; t += 9.7) frames.push_back(t);
    const auto worst = differential(scene, frames, GetParam().isa, GetParam().options());
    EXPECT_LE(worst.excess, 1.0) << name << ": " << worst.where;
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, EngineDifferential, ::testing::ValuesIn(engine_test::variants()),
                         engine_test::variant_name);

// ---- hand-built scenes --------------------------------------------------------------------------

using content::F3;
using content::ModelBuilder;

template <std::size_t N>
Key<N> key(u32 frame, std::array<float, N> value, u32 interpolation,
           std::array<float, N> differential = {}) {
  Key<N> k;
  k.key = frame;
  k.interpolation = interpolation;
  for (std::size_t i = 0; i < N; ++i) {
    k.value[i] = value[i];
    k.differential[i] = differential[i];
  }
  return k;
}

// An animated translation on a group (so children move).
void moving(content::GroupBuilder g, float scale = 1) {
  g.translation_key(0, {0.5f * scale, 0.0f, 0.1f}, interp::kHermite, {0.02f, 0.01f, 0.0f});
  g.translation_key(12, {0.9f * scale, 0.6f, -0.2f}, interp::kLinear);
  g.translation_key(30, {0.1f, 1.1f * scale, 0.4f}, interp::kConst);
}

void rotating(content::GroupBuilder g) {
  ChannelBlock& cb = *g.raw().channels;
  cb.rotate_x = {key<1>(0, {0.1f}, interp::kHermite, {0.05f}), key<1>(20, {1.3f}, interp::kLinear),
                 key<1>(40, {-0.7f}, interp::kConst)};
  cb.rotate_y = {key<1>(5, {-0.4f}, interp::kLinear),
                 key<1>(25, {0.9f}, interp::kHermite, {-0.02f}), key<1>(35, {0.2f}, interp::kFull)};
  cb.rotate_z = {key<1>(0, {2.0f}, interp::kHermite, {0.1f}), key<1>(33, {-1.0f}, interp::kLinear)};
  cb.use_animation_channel |= channel_bit(Channel::kRotateX) | channel_bit(Channel::kRotateY) |
                              channel_bit(Channel::kRotateZ);
}

struct Case {
  std::string name;
  std::function<File()> make;
  bool animated = true;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  auto add = [&](std::string name, std::function<void(ModelBuilder&)> f, bool animated = true) {
    out.push_back({std::move(name),
                   [f] {
                     ModelBuilder b;
                     f(b);
                     return b.build();
                   },
                   animated});
  };

  // ---- channels and interpolation types (§1, §2) ----
  for (u32 type : {interp::kConst, interp::kFull, interp::kLinear, interp::kHermite, 7u}) {
    add("translation_type" + std::to_string(type), [type](ModelBuilder& b) {
      auto g = b.group();
      g.raw().channels->translation = {key<3>(2, {1, 2, 3}, type, {0.3f, -0.2f, 0.1f}),
                                       key<3>(9, {-1, 0.5f, 4}, type, {-0.1f, 0.4f, 0.0f}),
                                       key<3>(10, {2, 2, 2}, interp::kHermite, {1, 1, 1}),
                                       key<3>(25, {0, -3, 1}, type, {0, 0, 0})};
      g.raw().channels->use_animation_channel |= channel_bit(Channel::kTranslation);
      const u32 p = b.obj("p").anim(g);
      auto cg = b.group();
      rotating(cg);
      b.obj("c").parent(p).anim(cg);
    });
  }
  for (u32 order : {rot_order::kXYZ, rot_order::kXZY, rot_order::kYXZ, rot_order::kYZX,
                    rot_order::kZXY, rot_order::kZYX, 0x00010101u}) {
    add("euler_order_" + std::to_string(order), [order](ModelBuilder& b) {
      auto g = b.group();
      rotating(g);
      g.rot_order(order);
      moving(g);
      const u32 p = b.obj().anim(g);
      auto cg = b.group();
      cg.translation(0.3f, 0.7f, -0.2f);
      b.obj().parent(p).anim(cg);
    });
  }
  add("single_rotation_axes", [](ModelBuilder& b) {
    for (int axis = 0; axis < 3; ++axis) {
      auto g = b.group();
      std::vector<AngleKey> keys = {key<1>(0, {0.2f}, interp::kLinear),
                                    key<1>(16, {2.5f}, interp::kLinear)};
      ChannelBlock& cb = *g.raw().channels;
      (axis == 0 ? cb.rotate_x : axis == 1 ? cb.rotate_y : cb.rotate_z) = keys;
      cb.use_animation_channel |= channel_bit(static_cast<Channel>(1 + axis));
      g.translation(1, 0, 0);
      b.obj().anim(g);
    }
  });
  add("rotate_axis", [](ModelBuilder& b) {
    auto g = b.group();
    ChannelBlock& cb = *g.raw().channels;
    // Axis through zero between keys 1 and 2 (interpolated |axis| < ε at frame 15: key i's axis).
    cb.rotate_axis = {key<4>(0, {0, 0, 1, 0.3f}, interp::kLinear),
                      key<4>(10, {1, 1, 0, 1.2f}, interp::kLinear),
                      key<4>(20, {-1, -1, 0, 2.0f}, interp::kHermite, {0.1f, 0, 0, 0.05f}),
                      key<4>(30, {0, 0, 0, 1.0f}, interp::kLinear),  // zero stored axis: R = I
                      key<4>(40, {0, 0, 0, 0.5f}, interp::kConst)};
    cb.use_animation_channel |= channel_bit(Channel::kRotateAxis);
    moving(g);
    const u32 p = b.obj().anim(g);
    auto cg = b.group();
    cg.translation(0, 1, 0);
    b.obj().parent(p).anim(cg);
  });
  add("orientation_xy", [](ModelBuilder& b) {
    auto g = b.group();
    ChannelBlock& cb = *g.raw().channels;
    cb.orientation_xy = {
        key<6>(0, {1, 0, 0, 0, 1, 0}, interp::kLinear),
        key<6>(10, {0, 2, 0, -1, 0, 0.5f}, interp::kHermite, {0.1f, 0, 0.05f, 0, 0.02f, 0}),
        key<6>(20, {1, 1, 0, 2, 2, 0}, interp::kLinear),  // Y ∥ X: fallback y
        key<6>(30, {0, 0, 0, 0, 0, 1}, interp::kLinear),  // X = 0: x = x̂
        key<6>(40, {0.3f, -0.2f, 0.9f, 0.5f, 0.5f, 0.5f}, interp::kConst)};
    cb.use_animation_channel |= channel_bit(Channel::kOrientationXY);
    moving(g);
    const u32 p = b.obj().anim(g);
    auto cg = b.group();
    cg.translation(0, 0, 1);
    b.obj().parent(p).anim(cg);
  });
  add("unique_scale_chain", [](ModelBuilder& b) {
    u32 parent = kNone;
    for (int i = 0; i < 4; ++i) {
      auto g = b.group();
      g.unique_scale_key(0, {1.5f, 0.5f, 1}, interp::kHermite, {0.01f, 0.02f, 0});
      g.unique_scale_key(20, {0.8f, 2.0f, 1.2f}, interp::kLinear);
      g.translation(0.5f, 0.2f, 0);
      g.rotate_z_key(0, 0.3f, interp::kLinear).rotate_z_key(20, 1.1f, interp::kLinear);
      auto o = b.obj().anim(g);
      if (parent != kNone) o.parent(parent);
      parent = o;
    }
  });
  add("classical_scale_chain_shears", [](ModelBuilder& b) {
    u32 parent = kNone;
    for (int i = 0; i < 4; ++i) {
      auto g = b.group();
      g.classical_scale_key(0, {1.5f, 0.5f, 1}, interp::kHermite, {0.01f, 0.02f, 0});
      g.classical_scale_key(20, {0.8f, 2.0f, 1.2f}, interp::kLinear);
      g.translation(0.5f, 0.2f, 0);
      g.rotate_y_key(0, 0.3f, interp::kLinear).rotate_y_key(20, 1.1f, interp::kLinear);
      auto o = b.obj().anim(g);
      if (parent != kNone) o.parent(parent);
      parent = o;
    }
  });
  add("mixed_scale_modes", [](ModelBuilder& b) {
    auto g0 = b.group();
    g0.classical_scale(2, 1, 0.5f)
        .rotate_x_key(0, 0.2f, interp::kLinear)
        .rotate_x_key(9, 1.0f, interp::kLinear);
    const u32 a = b.obj().anim(g0);
    auto g1 = b.group();
    g1.unique_scale(0.5f, 3, 1).translation(1, 1, 0).rotate_z(0.7f);
    const u32 c = b.obj().parent(a).anim(g1);
    auto g2 = b.group();
    g2.classical_scale_key(0, {1, 2, 3}, interp::kLinear)
        .classical_scale_key(10, {3, 2, 1}, interp::kLinear);
    g2.translation(0, 1, 0).rotate_y(0.4f);
    b.obj().parent(c).anim(g2);
  });
  add("presence_rules", [](ModelBuilder& b) {
    // Non-increasing keys: absent. Bit set without keys, keys without bit: absent.
    auto g = b.group();
    g.raw().channels->translation = {key<3>(5, {1, 1, 1}, interp::kLinear),
                                     key<3>(5, {2, 2, 2}, interp::kLinear)};
    g.raw().channels->rotate_x = {key<1>(0, {1.0f}, interp::kLinear),
                                  key<1>(10, {2.0f}, interp::kLinear)};
    g.raw().channels->use_animation_channel = channel_bit(Channel::kTranslation) |
                                              channel_bit(Channel::kRotateY) |
                                              channel_bit(Channel::kUniqueScale);
    g.raw().channels->rotate_y = {key<1>(0, {0.5f}, interp::kLinear),
                                  key<1>(10, {-0.5f}, interp::kLinear)};
    const u32 p = b.obj().anim(g);
    // Precedence: RotateAxis > OrientationXY > RotateX/Y/Z; UniqueScale > ClassicalScale.
    auto h = b.group();
    h.rotate_axis({0, 1, 0}, 0.8f).orientation_xy({0, 1, 0}, {1, 0, 0}).rotate_z(1.0f);
    h.unique_scale_key(0, {2, 2, 2}, interp::kLinear)
        .unique_scale_key(10, {1, 3, 1}, interp::kLinear);
    h.classical_scale(0.5f, 0.5f, 0.5f);
    const u32 q = b.obj().parent(p).anim(h);
    auto k = b.group();
    k.orientation_xy({0, 0, 1}, {0, 1, 0}).rotate_x(1.0f).translation(1, 0, 0);
    b.obj().parent(q).anim(k);
  });
  // Channels on the same frames share one track (T + Euler, T + Euler + unique or classical
  // scale, Euler alone); one frame apart they do not.
  for (int variant = 0; variant < 5; ++variant) {
    add("merged_tracks_" + std::to_string(variant), [variant](ModelBuilder& b) {
      u32 parent = kNone;
      for (int i = 0; i < 3; ++i) {
        auto g = b.group();
        const u32 shift = variant == 4 ? 1u : 0u;  // translation keys one frame later: no merge
        g.translation_key(0 + shift, {0.3f, 0.1f * static_cast<float>(i), 0}, interp::kHermite,
                          {0.01f, 0, 0.02f});
        g.translation_key(9 + shift, {0.6f, 0.2f, -0.1f}, interp::kLinear);
        g.translation_key(21 + shift, {0.2f, 0.5f, 0.3f}, interp::kConst);
        ChannelBlock& cb = *g.raw().channels;
        cb.rotate_x = {key<1>(0, {0.2f}, interp::kHermite, {0.03f}),
                       key<1>(9, {1.1f}, interp::kLinear), key<1>(21, {-0.4f}, interp::kLinear)};
        cb.rotate_z = {key<1>(0, {-0.5f}, interp::kLinear),
                       key<1>(9, {0.7f}, interp::kHermite, {0.1f}),
                       key<1>(21, {0.9f}, interp::kConst)};
        cb.use_animation_channel |= channel_bit(Channel::kRotateX) | channel_bit(Channel::kRotateZ);
        if (variant == 1 || variant == 4)
          cb.unique_scale = {key<3>(0, {1, 2, 1}, interp::kLinear),
                             key<3>(9, {2, 1, 1}, interp::kHermite, {0.1f, 0, 0}),
                             key<3>(21, {1, 1, 3}, interp::kLinear)};
        if (variant == 2)
          cb.classical_scale = {key<3>(0, {1, 2, 1}, interp::kLinear),
                                key<3>(9, {2, 1, 0.5f}, interp::kLinear),
                                key<3>(21, {1, 1, 3}, interp::kLinear)};
        if (variant == 3) cb.translation.clear();  // Euler alone (merged X and Z)
        if (!cb.unique_scale.empty())
          cb.use_animation_channel |= channel_bit(Channel::kUniqueScale);
        if (!cb.classical_scale.empty())
          cb.use_animation_channel |= channel_bit(Channel::kClassicalScale);
        if (cb.translation.empty()) cb.use_animation_channel &= ~channel_bit(Channel::kTranslation);
        g.rot_order(rot_order::kZXY);
        auto o = b.obj().anim(g);
        if (parent != kNone) o.parent(parent);
        parent = o;
      }
    });
  }
  add("no_group_nodes", [](ModelBuilder& b) {
    auto g = b.group();
    moving(g);
    const u32 p = b.obj().anim(g);
    const u32 q = b.obj().parent(p);  // no AnimGroup: identity
    auto h = b.group();
    rotating(h);
    h.translation(0, 2, 0);
    b.obj().parent(q).anim(h);
  });

  // ---- NIFF 1.0 path (§2.1) ----
  add("niff1_static_full", [](ModelBuilder& b) {
    auto s = b.group();
    s.niff1_static({1, 2, 3}, {0.1f, 0.2f, 0.3f}, {1, 2, 0.5f}).rot_order(rot_order::kZXY);
    const u32 p = b.obj().anim(s);
    auto f = b.group();
    for (int k = 0; k < 12; ++k) {
      const float i = static_cast<float>(k);
      f.niff1_full({0.1f * i, 0.0f, -0.05f * i}, {0.2f * i, 0.1f, 0.0f}, {1.0f + 0.1f * i, 1, 1});
    }
    b.obj().parent(p).anim(f);
  });
  for (u32 type : {interp1::kStatic, interp1::kLinear, interp1::kSlowIn, interp1::kSlowOut,
                   interp1::kSlow, 3u}) {
    add(
        "niff1_key_type" + std::to_string(type),
        [type](ModelBuilder& b) {
          auto g = b.group();
          g.niff1_key(3, {0, 0, 0}, {0, 0, 0}, {1, 1, 1}, type);
          g.niff1_key(11, {2, 1, 0}, {0.5f, 1.0f, -0.5f}, {2, 1, 1}, type);
          g.niff1_key(20, {-1, 3, 2}, {1.5f, 0.0f, 0.5f}, {1, 0.5f, 2}, type);
          g.niff1_key(21, {0, 0, 1}, {0, 0, 0}, {1, 1, 1}, type);
          g.rot_order(rot_order::kYZX);
          const u32 p = b.obj().anim(g);
          auto c = b.group();
          c.niff1_static({0.5f, 0, 0});
          b.obj().parent(p).anim(c);
        },
        type != interp1::kStatic && type != 3u);
  }
  add("niff1_identity_cases", [](ModelBuilder& b) {
    auto g = b.group();  // non-increasing KEY records: identity
    g.niff1_key(5, {1, 1, 1}).niff1_key(5, {2, 2, 2});
    const u32 p = b.obj().anim(g);
    auto h = b.group();  // a record whose tag does not match anim_type: identity
    h.niff1_static({3, 3, 3});
    h.raw().records[0].tag = tag::kAnimFull;
    const u32 q = b.obj().parent(p).anim(h);
    auto e = b.group();  // anim_num = 0
    e.raw().anim_type = static_cast<u32>(AnimType::kKey);
    const u32 r = b.obj().parent(q).anim(e);
    auto m = b.group();
    moving(m);
    b.obj().parent(r).anim(m);
  });
  add("billboards", [](ModelBuilder& b) {
    auto tg = b.group();
    moving(tg, 3);
    const u32 look = b.obj("look").anim(tg);
    auto ug = b.group();
    ug.translation_key(0, {0, 5, 0}, interp::kLinear)
        .translation_key(30, {3, 5, 1}, interp::kLinear);
    const u32 up = b.obj("up").anim(ug);
    auto pg = b.group();
    pg.translation_key(0, {-1, 0, 0}, interp::kLinear)
        .translation_key(20, {1, -1, 2}, interp::kLinear);
    pg.rotate_x(0.4f);
    const u32 holder = b.obj("holder").anim(pg);
    auto bb1 = b.group();
    bb1.billboard(look, up);
    b.obj("bb_up").parent(holder).anim(bb1);
    auto bb2 = b.group();
    bb2.billboard(look, kNone);
    b.obj("bb_none").parent(holder).anim(bb2);
    auto bb3 = b.group();
    bb3.billboard(999, up);  // look-at out of range: degenerate primary
    b.obj("bb_degenerate").parent(holder).anim(bb3);
  });

  // ---- constraints (§4) ----
  for (int slot = 0; slot < kConstraintCount; ++slot) {
    add("constraint_" + std::string(constraint_name(static_cast<Constraint>(slot))),
        [slot](ModelBuilder& b) {
          auto tg = b.group();
          moving(tg, 2);
          rotating(tg);
          tg.unique_scale_key(0, {1, 2, 0.5f}, interp::kLinear)
              .unique_scale_key(20, {2, 1, 1}, interp::kLinear);
          const u32 target = b.obj("target").anim(tg);
          auto kg = b.group();  // a classical-scaled branch, for the ClassicalScaleConstraint
          kg.classical_scale_key(0, {2, 3, 0.5f}, interp::kLinear)
              .classical_scale_key(20, {1, 1, 4}, interp::kLinear);
          const u32 kparent = b.obj("kparent").anim(kg);
          auto ktg = b.group();
          ktg.classical_scale(1.5f, 0.25f, 2);
          const u32 ktarget = b.obj("ktarget").parent(kparent).anim(ktg);
          auto pg = b.group();
          pg.classical_scale(0.5f, 2, 0);  // a zero component of κ_p
          pg.translation(1, 0, 0)
              .rotate_z_key(0, 0.3f, interp::kLinear)
              .rotate_z_key(30, 1.5f, interp::kLinear);
          const u32 parent = b.obj("parent").anim(pg);
          auto ng = b.group();
          ng.translation(0.5f, 1, 0).rotate_x(0.6f).classical_scale(1, 2, 3);
          ng.constraint(static_cast<Constraint>(slot), NodeList::kObj,
                        slot == static_cast<int>(Constraint::kClassicalScale) ? ktarget : target);
          const u32 n = b.obj("constrained").parent(parent).anim(ng);
          auto cg = b.group();
          cg.translation(0, 0.5f, 0.5f);
          b.obj("child").parent(n).anim(cg);
        });
  }
  const std::pair<Constraint, Constraint> kPairs[] = {
      {Constraint::kDirection, Constraint::kUpVector},
      {Constraint::kDirection, Constraint::kPreferredAxis},
      {Constraint::kUpVector, Constraint::kPreferredAxis}};
  for (const auto& pair : kPairs) {
    const Constraint first = pair.first, second = pair.second;  // clang 14 cannot capture bindings
    add("aim_pair_" + std::string(constraint_name(first)) + "_" +
            std::string(constraint_name(second)),
        [first, second](ModelBuilder& b) {
          auto ag = b.group();
          moving(ag, 4);
          const u32 a = b.obj().anim(ag);
          auto sg = b.group();
          sg.translation_key(0, {0, 0, 5}, interp::kLinear)
              .translation_key(40, {5, 1, 0}, interp::kLinear);
          const u32 s = b.obj().anim(sg);
          auto ng = b.group();
          ng.translation(-1, -1, 0).rotate_y(0.3f);
          ng.constraint(first, NodeList::kObj, a).constraint(second, NodeList::kObj, s);
          b.obj().anim(ng);
        });
  }
  add("aim_three_and_orientation_with_aim", [](ModelBuilder& b) {
    auto ag = b.group();
    moving(ag, 3);
    rotating(ag);
    const u32 a = b.obj().anim(ag);
    auto sg = b.group();
    sg.translation(0, 4, 1);
    const u32 s = b.obj().anim(sg);
    auto n1 = b.group();  // three aims: PreferredAxis ignored
    n1.constraint(Constraint::kDirection, NodeList::kObj, a)
        .constraint(Constraint::kUpVector, NodeList::kObj, s)
        .constraint(Constraint::kPreferredAxis, NodeList::kObj, a);
    b.obj().anim(n1);
    auto n2 = b.group();  // Orientation with an aim: Orientation wins
    n2.constraint(Constraint::kOrientation, NodeList::kObj, a)
        .constraint(Constraint::kDirection, NodeList::kObj, s);
    n2.rotate_x(0.5f);
    b.obj().anim(n2);
    auto n3 = b.group();  // a degenerate aim: target at the node itself
    n3.constraint(Constraint::kDirection, NodeList::kObj, s).translation(0, 4, 1);
    b.obj().anim(n3);
  });

  // ---- IK (§6) ----
  for (int variant = 0; variant < 8; ++variant) {
    add("ik_variant" + std::to_string(variant), [variant](ModelBuilder& b) {
      auto hg = b.group();
      moving(hg);
      hg.rotate_y_key(0, 0.0f, interp::kLinear).rotate_y_key(40, 1.5f, interp::kLinear);
      const u32 hips = b.obj("hips").anim(hg);
      auto tg = b.group();
      tg.translation_key(0, {0.5f, -1.0f, 0.3f}, interp::kLinear)
          .translation_key(20, {0.1f, -0.3f, 0.9f}, interp::kHermite, {0.01f, 0.02f, 0})
          .translation_key(40, {3.0f, 0.0f, 0.0f}, interp::kLinear);  // out of reach at the end
      const u32 goal = b.obj("goal").anim(tg);
      auto ug = b.group();
      ug.translation_key(0, {0, 0, 2}, interp::kLinear)
          .translation_key(40, {1, 1, 2}, interp::kLinear);
      const u32 upt = b.obj("up").anim(ug);
      auto cr = b.chain_root();
      auto crg = b.group();
      crg.translation(0, -0.1f, 0).rotate_x(0.2f);
      cr.anim(crg);
      auto j0 = b.joint(variant == 5 ? 0.0f : 0.6f);
      auto j1 = b.joint(0.5f);
      auto e = b.effector();
      cr.first_joint(j0);
      if (variant == 2) {
        j0.effector(e);  // one-joint chain
      } else if (variant == 6) {
        j0.next(j1);  // broken: no effector
      } else {
        j0.next(j1);
        j1.effector(e);
      }
      if (variant == 1) j0.down();
      if (variant == 4) j0.resplane({0, 1, 1});
      auto j0g = b.group();
      if (variant == 3) j0g.constraint(Constraint::kUpVector, NodeList::kObj, upt);
      if (variant == 4) j0g.constraint(Constraint::kPreferredAxis, NodeList::kObj, upt);
      // Joint UniqueScale with two keys stretches the bone; Joint rotation/translation ignored.
      j0g.unique_scale_key(0, {1, 1, 1}, interp::kLinear)
          .unique_scale_key(40, {1.5f, 2, 2}, interp::kLinear);
      j0g.rotate_x(1.0f).translation(5, 5, 5);
      j0.anim(j0g);
      auto j1g = b.group();
      j1g.unique_scale(3, 3, 3);  // one key: not used
      j1.anim(j1g);
      auto eg = b.group();
      if (variant == 0 || variant == 7)
        eg.constraint(Constraint::kPosition, NodeList::kObj, goal);
      else
        eg.translation_key(0, {0.3f, -0.6f, 0.2f}, interp::kLinear)
            .translation_key(40, {0.0f, -0.05f, 0.0f}, interp::kLinear);  // too close at the end
      eg.rotate_z_key(0, 0.2f, interp::kLinear).rotate_z_key(40, 1.2f, interp::kLinear);
      e.anim(eg);
      if (variant == 7)
        b.scene_chain_root(cr);  // on the scene root
      else
        b.obj_at(hips).chain_root(cr);
      auto fg = b.group();
      fg.translation(0.1f, 0, 0).rotate_z(0.3f);
      const u32 foot = b.obj("foot").anim(fg);
      e.hang(foot);
      auto kg = b.group();
      kg.translation(0, 0.2f, 0);
      const u32 knee = b.obj("knee_pad").anim(kg);
      j1.hang(knee);
      auto og = b.group();  // an Obj aiming at the effector tip
      og.constraint(Constraint::kDirection, NodeList::kEffector, e).translation(2, 2, 2);
      b.obj("watcher").anim(og);
    });
  }
  add("ik_joint_in_no_chain", [](ModelBuilder& b) {
    auto j = b.joint(1.0f);
    auto g = b.group();
    moving(g);
    const u32 o = b.obj().anim(g);
    j.hang(o);
  });
  return out;
}

// White-box: the merge decisions behind the merged_tracks cases (clip_data.hpp track classes).
TEST(EngineCompile, ChannelsOnTheSameFramesShareOneTrack) {
  const std::array<std::array<std::uint32_t, compiler::kTrackClassCount>, 5> expected = {{
      // scalar, vec3, axis, vec6, vec9, hold9 tracks for the three Objs
      {0, 0, 0, 3, 0, 0},  // T + Euler
      {0, 0, 0, 0, 3, 0},  // T + Euler + UniqueScale
      {0, 0, 0, 0, 3, 0},  // T + Euler + ClassicalScale
      {0, 3, 0, 0, 0, 0},  // Euler (X, Z) alone
      {0, 9, 0, 0, 0, 0},  // translation a frame later: T, Euler, U each their own
  }};
  const std::vector<Case> all = cases();
  for (int v = 0; v < 5; ++v) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const Case& c) {
      return c.name == "merged_tracks_" + std::to_string(v);
    });
    ASSERT_NE(it, all.end());
    const File file = it->make();
    const auto clip = compile(Scene(file, "m.niff"));
    EXPECT_EQ(compiler::ClipAccess::data(*clip).layout->track_count,
              expected[static_cast<std::size_t>(v)])
        << v;
  }
}

class EngineCoverage : public ::testing::TestWithParam<engine_test::Variant> {};

TEST_P(EngineCoverage, HandBuiltScenesMatchReference) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const File file = c.make();
    const Scene scene(file, "case.niff");
    ASSERT_FALSE(scene.nodes().empty());
    const auto frames = engine_test::probe_frames(scene);
    const auto worst =
        engine_test::differential(scene, frames, GetParam().isa, GetParam().options());
    EXPECT_LE(worst.excess, 1.0) << worst.where;
    if (c.animated) {
      const auto a = reference::evaluate(scene, 4.5);
      const auto z = reference::evaluate(scene, 17.25);
      bool differs = false;
      for (std::size_t n = 0; n < a.size(); ++n)
        if (a[n].world != z[n].world) differs = true;
      EXPECT_TRUE(differs) << "scene is not animated between frames 4.5 and 17.25";
    }
  }
}

// An aim at a target at the node's own position, far from the origin (the fuzz finding
// regress_zero_aim_large_position.niff: a chain root aiming at an Obj of its own AnimGroup at
// (13953, 142, −5318)). Both are equal doubles in the reference, a vector of length 0 and §4.2's
// degenerate frame. The engine keeps the target's position in float; the node aims from its own
// position as kept (rule_bodies.hpp, N::kept), so it takes the degenerate frame too. Aiming from
// its double position, it aimed at the half ulp (up to 5e-4 here) between the two.
TEST_P(EngineCoverage, AnAimAtItsOwnPositionFarFromTheOriginIsDegenerate) {
  ModelBuilder b;
  auto pg = b.group();
  pg.translation(13948.7f, 6438.5f, -5312.5f)
      .rotate_z_key(0, 0.3f, interp::kLinear)
      .rotate_z_key(30, 1.4f, interp::kLinear);
  const u32 parent = b.obj("parent").anim(pg);
  const u32 lead = b.obj("lead").anim(b.group().rotate_x(0.4f));
  // The target: an OrientationConstraint leaves its position as the node's, along the same
  // double path.
  auto tg = b.group();
  tg.translation(4.545f, -6296.3984f, -5.3030529f)
      .constraint(Constraint::kOrientation, NodeList::kObj, lead);
  const u32 target = b.obj("target").parent(parent).anim(tg);
  auto ng = b.group();
  ng.translation(4.545f, -6296.3984f, -5.3030529f)
      .rotate_y(0.3f)
      .constraint(Constraint::kUpVector, NodeList::kObj, target)
      .constraint(Constraint::kPreferredAxis, NodeList::kObj, target);
  b.obj("node").parent(parent).anim(ng);
  const File file = b.build();
  const Scene scene(file, "far.niff");
  const auto frames = engine_test::probe_frames(scene);
  for (double f : frames) {  // not vacuous: the reference takes the degenerate branch
    const auto ref = reference::evaluate(scene, f);
    for (int k = 12; k < 15; ++k) ASSERT_EQ(ref[3].world[k], ref[2].world[k]) << f;
    ASSERT_GT(std::fabs(ref[3].world[12]), 1e3) << f;
  }
  const auto worst = engine_test::differential(scene, frames, GetParam().isa, GetParam().options());
  EXPECT_LE(worst.excess, 1.0) << worst.where;
}

// Constraint targets resolved across files (§4.3): a scene of two files.
TEST_P(EngineCoverage, ExternalTargetAcrossFiles) {
  ModelBuilder a;
  auto ag = a.group();
  moving(ag, 2);
  rotating(ag);
  a.obj("Lead").anim(ag);
  ModelBuilder b;
  auto bg = b.group();
  bg.external(Constraint::kOrientation, "lead.niff", "Lead").translation(1, 1, 1);
  b.obj("Follower").anim(bg);
  auto cg = b.group();
  cg.external(Constraint::kPosition, "lead.niff", "Lead").rotate_x(0.3f);
  b.obj("Stalker").anim(cg);
  const File fa = a.build(), fb = b.build();
  const Scene scene({{&fb, "dir/follow.niff"}, {&fa, "dir/lead.niff"}});
  const auto worst = engine_test::differential(scene, engine_test::probe_frames(scene),
                                               GetParam().isa, GetParam().options());
  EXPECT_LE(worst.excess, 1.0) << worst.where;
  // Files with different clip ranges loop differently: one frame per file.
  const auto clip = compile(scene, GetParam().options());
  Evaluator ev(clip, EvaluatorOptions{GetParam().isa});
  std::vector<float> world(ev.world_floats());
  const std::vector<double> frames = {3.5, 27.25};
  ev.evaluate(frames, world);
  engine_test::Worst w2;
  engine_test::compare(reference::evaluate(scene, frames), world, "per-file frames", w2);
  EXPECT_LE(w2.excess, 1.0) << w2.where;
}

INSTANTIATE_TEST_SUITE_P(Isa, EngineCoverage, ::testing::ValuesIn(engine_test::variants()),
                         engine_test::variant_name);

}  // namespace
}  // namespace niff2
