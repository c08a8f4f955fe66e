// Step 5 of compile (compile/compile_steps.hpp, assign_slots): slots are a permutation of the
// nodes in which the nodes with the same inputs are neighbours, and the layout's counts follow.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <tuple>

#include "biped.hpp"
#include "compile/compile_steps.hpp"
#include "generate.hpp"

namespace niff2::compiler {
namespace {

// What makes two nodes' inputs the same (one section, one rotation kernel call).
using Inputs = std::tuple<std::size_t, Source, Merge, RotationKind, std::uint8_t, std::uint8_t>;

void expect_slot_contract(const Scene& scene) {
  Layout layout;
  const SlotAssignment slots = assign_slots(scene, layout);
  const std::size_t n = scene.nodes().size();
  ASSERT_EQ(slots.slot.size(), n);
  ASSERT_EQ(slots.node_of_slot.size(), n);
  ASSERT_EQ(slots.spec.size(), n);
  std::vector<int> taken(n, 0);
  for (std::uint32_t s = 0; s < n; ++s) {
    const NodeId v = slots.node_of_slot[s];
    ASSERT_LT(v, n);
    ++taken[v];
    EXPECT_EQ(slots.slot[v], s);
    const LocalSpec own = node_spec(scene.node(v));  // each node keeps its own spec
    EXPECT_EQ(slots.spec[v].group, own.group);
    EXPECT_EQ(slots.spec[v].flags, own.flags);
  }
  EXPECT_EQ(taken, std::vector<int>(n, 1));  // a permutation

  // The slots of each kind of inputs form one run.
  std::map<Inputs, std::pair<std::uint32_t, std::uint32_t>> runs;  // first slot, slot count
  for (std::uint32_t s = 0; s < n; ++s) {
    const NodeId v = slots.node_of_slot[s];
    const LocalSpec& spec = slots.spec[v];
    const Inputs inputs{scene.node(v).ref.file, spec.source,      spec.merge,
                        spec.rotation,          spec.euler_order, spec.flags};
    const auto it = runs.try_emplace(inputs, s, 0).first;
    EXPECT_EQ(it->second.first + it->second.second, s)
        << "slot " << s << " (node " << v << ") is apart from the others with its inputs";
    ++it->second.second;
  }

  EXPECT_EQ(layout.node_count, n);
  EXPECT_EQ(layout.slot_count, n);
  EXPECT_EQ(layout.file_count, scene.file_count());
  EXPECT_EQ(layout.padded_slots % kSlotPadding, 0u);  // whole tiles, at least one
  EXPECT_GE(layout.padded_slots, std::max<std::size_t>(n, kSlotPadding));
  EXPECT_LT(layout.padded_slots, std::max<std::size_t>(n, 1) + kSlotPadding);
}

TEST(CompileSlots, Biped) {
  const File biped = content::make_biped();
  expect_slot_contract(Scene(biped, "biped.niff"));
}

TEST(CompileSlots, RandomFiles) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const File file = content::make_random_file(seed);
    expect_slot_contract(Scene(file, "random.niff"));
  }
}

TEST(CompileSlots, TwoFilesKeepTheirSlotsApart) {
  // The same rig twice: equal inputs but different time axes (files), so different runs.
  const File a = content::make_demo_file(7, 3), b = content::make_demo_file(7, 3);
  expect_slot_contract(Scene({{&a, "a.niff"}, {&b, "b.niff"}}));
}

TEST(CompileSlots, EmptySceneHasOneTile) {
  const File empty = content::make_minimal_niff2();
  const Scene scene(empty, "empty.niff");
  ASSERT_TRUE(scene.nodes().empty());
  expect_slot_contract(scene);
}

}  // namespace
}  // namespace niff2::compiler
