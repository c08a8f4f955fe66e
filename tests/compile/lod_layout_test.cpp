// Level of detail in the compiled clip (compile/lod_layout.cpp): the bands of Layout::lod (their
// bounds, merged where the set does not change, each band's set that of lod_active_nodes) and
// reduce_layout (exactly the active nodes' tracks, rotation runs and schedule entries; the whole
// set gives the layout back; a set an active node reads out of is refused).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <vector>

#include "compile/clip_data.hpp"
#include "compile/lod_layout.hpp"
#include "crowd_rigs.hpp"
#include "generate.hpp"
#include "model_builder.hpp"
#include "niff2/engine.hpp"

namespace niff2::compiler {
namespace {

using content::ModelBuilder;

// Objs 0 root (LOD links 1 at 10, 2 at 20), 3 child of 1; every Obj animated so that each has
// tracks. Bands by hand: d < 10 leaves out {2}; 10 <= d < 20 leaves out {1, 3}; d >= 20 and NaN
// leave out {1, 2, 3}.
File two_lod_file() {
  ModelBuilder b;
  auto root =
      b.obj("root").anim(b.group().translation_key(0, {0, 0, 0}).translation_key(10, {1, 2, 3}));
  auto a = b.obj("a").anim(b.group().rotate_z_key(0, 0).rotate_z_key(10, 1));
  b.obj("b").anim(b.group().translation_key(0, {1, 0, 0}).translation_key(10, {0, 1, 0}));
  b.obj("a_child").anim(b.group().rotate_x_key(0, 0.5f).rotate_x_key(10, -1));
  root.lod(1, 10).lod(2, 20);
  a.child(3);
  return b.build();
}

std::vector<std::uint8_t> row(const LodTable& t, std::size_t band, std::size_t nodes) {
  return {t.active.begin() + static_cast<std::ptrdiff_t>(band * nodes),
          t.active.begin() + static_cast<std::ptrdiff_t>((band + 1) * nodes)};
}

TEST(CompileLodLayout, BandsOfTwoLods) {
  const File f = two_lod_file();
  const Scene s(f, "lod.niff");
  const LodTable t = lod_table(s);
  EXPECT_EQ(std::vector<double>(t.bounds.begin(), t.bounds.end()), (std::vector<double>{10, 20}));
  ASSERT_EQ(t.band_count(), 3u);
  EXPECT_EQ(row(t, 0, 4), (std::vector<std::uint8_t>{1, 1, 0, 1}));
  EXPECT_EQ(row(t, 1, 4), (std::vector<std::uint8_t>{1, 0, 1, 0}));
  EXPECT_EQ(row(t, 2, 4), (std::vector<std::uint8_t>{1, 0, 0, 0}));
  EXPECT_EQ(std::vector<std::uint8_t>(t.full.begin(), t.full.end()),
            (std::vector<std::uint8_t>{0, 0, 0}));
  EXPECT_EQ(t.band(-1e30), 0u);
  EXPECT_EQ(t.band(9.999), 0u);
  EXPECT_EQ(t.band(10), 1u);
  EXPECT_EQ(t.band(19.5), 1u);
  EXPECT_EQ(t.band(20), 2u);
  EXPECT_EQ(t.band(std::numeric_limits<double>::infinity()), 2u);
  EXPECT_EQ(t.band(std::numeric_limits<double>::quiet_NaN()), 2u);
  // The compiled clip carries the table.
  EXPECT_EQ(ClipAccess::data(*compile(s)).layout->lod, t);
}

// Obj 1 (root's LOD at 10) has LOD links 2 at 5 and 3 at 50. Sets by hand: d < 5: {3} out;
// 5 <= d < 10: {2} out; d >= 10: {1, 2, 3} out, whatever obj 1 selects (at 50 nothing changes:
// no bound there).
TEST(CompileLodLayout, BoundsWhereTheSetDoesNotChangeAreMerged) {
  ModelBuilder b;
  auto root = b.obj("root");
  auto a = b.obj("a");
  b.obj("x");
  b.obj("y");
  root.lod(1, 10);
  a.lod(2, 5).lod(3, 50);
  const File f = b.build();
  const Scene s(f, "nested.niff");
  const LodTable t = lod_table(s);
  EXPECT_EQ(std::vector<double>(t.bounds.begin(), t.bounds.end()), (std::vector<double>{5, 10}));
  ASSERT_EQ(t.band_count(), 3u);
  EXPECT_EQ(row(t, 0, 4), (std::vector<std::uint8_t>{1, 1, 1, 0}));
  EXPECT_EQ(row(t, 1, 4), (std::vector<std::uint8_t>{1, 1, 0, 1}));
  EXPECT_EQ(row(t, 2, 4), (std::vector<std::uint8_t>{1, 0, 0, 0}));
}

TEST(CompileLodLayout, NoLodLinksNoTable) {
  const File f = crowd_rigs::make_plain_rig(3, 4, 20);
  const Scene s(f, "plain.niff");
  const LodTable t = lod_table(s);
  EXPECT_TRUE(t.bounds.empty());
  EXPECT_TRUE(t.active.empty());
  EXPECT_EQ(t.band(5), 0u);
}

// What a layout evaluates: (slot, track) of every section entry, rotation slots, scheduled nodes.
struct Contents {
  std::set<std::pair<std::uint32_t, std::uint32_t>> tracks;  // (class, track) → slot below
  std::set<std::uint32_t> track_slots, rotation_slots, nodes;
};
Contents contents(const Layout& l) {
  Contents c;
  for (const Section& sec : l.sections)
    for (std::uint32_t i = 0; i < sec.count; ++i) {
      c.tracks.insert({static_cast<std::uint32_t>(sec.cls), sec.track_begin + i});
      c.track_slots.insert(sec.slot_begin + i);
    }
  for (const RotationRun& r : l.rotations)
    for (std::uint32_t i = 0; i < r.count; ++i) c.rotation_slots.insert(r.slot_begin + i);
  for (const Level& lv : l.levels) {
    for (std::uint32_t i = lv.batched_begin; i < lv.batched_end; ++i)
      c.nodes.insert(l.batched[i].node);
    for (std::uint32_t i = lv.special_begin; i < lv.special_end; ++i)
      c.nodes.insert(l.special[i].node);
  }
  return c;
}

// Every band of the generated files with LOD links (random files, seeds 0..59): the reduced
// layout keeps exactly the entries of the full one whose slot's node is active.
TEST(CompileLodLayout, ReducedLayoutKeepsTheActiveNodesEntries) {
  int bands = 0;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    const File f = content::make_random_file(seed);
    const Scene s(f, "random.niff");
    const auto clip = compile(s);
    const Layout& full = *ClipAccess::data(*clip).layout;
    if (full.lod.bounds.empty()) continue;
    std::vector<std::uint32_t> node_of(full.padded_slots + 1u, ~0u);
    for (const BatchedNode& b : full.batched) node_of[b.slot] = b.node;
    for (const SpecialNode& n : full.special) node_of[n.slot] = n.node;
    const Contents all = contents(full);
    for (std::size_t band = 0; band < full.lod.band_count(); ++band) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " band " + std::to_string(band));
      const std::vector<std::uint8_t> active = row(full.lod, band, full.node_count);
      const ReducedLayout r = reduce_layout(full, active);
      ++bands;
      const Contents got = contents(*r.layout);
      Contents want;
      for (const Section& sec : full.sections)
        for (std::uint32_t i = 0; i < sec.count; ++i)
          if (active[node_of[sec.slot_begin + i]] != 0) {
            want.tracks.insert({static_cast<std::uint32_t>(sec.cls), sec.track_begin + i});
            want.track_slots.insert(sec.slot_begin + i);
          }
      for (std::uint32_t slot : all.rotation_slots)
        if (active[node_of[slot]] != 0) want.rotation_slots.insert(slot);
      for (std::uint32_t v : all.nodes)
        if (active[v] != 0) want.nodes.insert(v);
      EXPECT_EQ(got.tracks, want.tracks);
      EXPECT_EQ(got.track_slots, want.track_slots);
      EXPECT_EQ(got.rotation_slots, want.rotation_slots);
      EXPECT_EQ(got.nodes, want.nodes);
      EXPECT_EQ(r.written, active);
      EXPECT_EQ(r.active_nodes, want.nodes.size());
      // The rest is the full layout's.
      EXPECT_EQ(r.layout->track_count, full.track_count);
      EXPECT_EQ(r.layout->chains, full.chains);
      EXPECT_EQ(r.layout->padded_slots, full.padded_slots);
    }
  }
  EXPECT_GE(bands, 10) << "too few random files with LOD links";
}

TEST(CompileLodLayout, TheWholeSetGivesTheLayoutBack) {
  const File f = two_lod_file();
  const Scene s(f, "lod.niff");
  const auto clip = compile(s);
  const Layout& full = *ClipAccess::data(*clip).layout;
  const std::vector<std::uint8_t> all(full.node_count, 1);
  EXPECT_EQ(*reduce_layout(full, all).layout, full);
}

TEST(CompileLodLayout, ASetThatIsNotClosedIsRefused) {
  const File f = two_lod_file();
  const Scene s(f, "lod.niff");
  const auto clip = compile(s);
  const Layout& full = *ClipAccess::data(*clip).layout;
  // a_child 3 without its parent a 1.
  EXPECT_THROW(reduce_layout(full, std::vector<std::uint8_t>{1, 0, 0, 1}), std::logic_error);
  EXPECT_THROW(reduce_layout(full, std::vector<std::uint8_t>{1, 1}), std::logic_error);
  EXPECT_NO_THROW(reduce_layout(full, std::vector<std::uint8_t>{1, 1, 0, 1}));
}

// lod_gap names what an active node reads of an inactive one, and lod_bands_closed agrees with it
// band by band and for all bands at once. Objs 0 root, 1 target, 2 constrained to 1 (a special
// node), 3 child of 2.
TEST(CompileLodLayout, GapsNameWhatIsRead) {
  ModelBuilder b;
  b.obj("root").anim(b.group().translation_key(0, {0, 0, 0}).translation_key(10, {1, 2, 3}));
  b.obj("target").anim(b.group().translation_key(0, {1, 0, 0}).translation_key(10, {0, 1, 0}));
  auto constrained = b.obj("constrained")
                         .anim(b.group().rotate_z_key(0, 0).rotate_z_key(10, 1).constraint(
                             Constraint::kOrientation, NodeList::kObj, 1));
  b.obj("child").anim(b.group().rotate_x_key(0, 0.5f).rotate_x_key(10, -1));
  constrained.child(3);
  const File f = b.build();
  const Scene s(f, "gaps.niff");
  const auto clip = compile(s);
  const Layout& full = *ClipAccess::data(*clip).layout;
  ASSERT_EQ(full.node_count, 4u);
  ASSERT_EQ(full.special.size(), 1u);
  std::vector<std::uint8_t> slot_on(std::size_t{full.padded_slots} + 1);
  std::vector<std::uint64_t> node_bits(full.node_count),
      slot_bits(std::size_t{full.padded_slots} + 1);
  const auto gap = [&](std::vector<std::uint8_t> active) {
    const auto g = lod_gap(full, active, slot_on);
    EXPECT_EQ(lod_bands_closed(full, active, 1, node_bits, slot_bits), !g.has_value());
    return g ? std::to_string(g->node) + " " + g->what : std::string("none");
  };
  EXPECT_EQ(gap({1, 1, 1, 1}), "none");
  EXPECT_EQ(gap({1, 0, 1, 1}), "2 a constraint target");
  EXPECT_EQ(gap({1, 1, 0, 1}), "3 the state");
  EXPECT_EQ(gap({1, 1, 0, 0}), "none");
  // Two bands at once: closed only when both are.
  std::vector<std::uint8_t> two = {1, 1, 1, 1, 1, 0, 1, 1};
  EXPECT_FALSE(lod_bands_closed(full, two, 2, node_bits, slot_bits));
  two[5] = 1;
  EXPECT_TRUE(lod_bands_closed(full, two, 2, node_bits, slot_bits));
}

}  // namespace
}  // namespace niff2::compiler
