// The graph algorithms of the Scene's schedule (engine/scene/graph.hpp, graph.cpp): compressed
// adjacency and Kahn's order with its smallest-id tie-break and longest-path levels (SEMANTICS.md
// §5). Every expected order and level is worked out by hand in the comments.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "scene/graph.hpp"

namespace niff2::scene {
namespace {

TEST(SceneGraph, AdjacencyKeepsEachVertexsSuccessorsInEdgeOrder) {
  // 0 → 3, 0 → 1 (in that order), 2 → 1, 2 → 0; 1 and 3 have none.
  const Adjacency g = make_adjacency(4, {{2, 1}, {0, 3}, {2, 0}, {0, 1}});
  EXPECT_EQ(g.start, (std::vector<std::size_t>{0, 2, 2, 4, 4}));
  EXPECT_EQ(g.target, (std::vector<Vertex>{3, 1, 1, 0}));
  const Adjacency empty = make_adjacency(3, {});
  EXPECT_EQ(empty.start, (std::vector<std::size_t>{0, 0, 0, 0}));
  EXPECT_TRUE(empty.target.empty());
}

TEST(SceneGraph, KahnTakesTheSmallestReadyVertexFirst) {
  // 4 → 1 → 0, 2 → 3 → 0. Ready {2, 4} → 2; ready {3, 4} → 3; ready {4} → 4; then 1, then 0.
  TopologicalOrder t;
  ASSERT_TRUE(kahn_order(make_adjacency(5, {{4, 1}, {1, 0}, {3, 0}, {2, 3}}), t));
  EXPECT_EQ(t.order, (std::vector<Vertex>{2, 3, 4, 1, 0}));
  EXPECT_EQ(t.level, (std::vector<std::uint32_t>{2, 1, 0, 1, 0}));
  EXPECT_EQ(t.level_count, 3u);
}

TEST(SceneGraph, ALevelIsTheLongestPathNotTheShortest) {
  // 0 → 2 directly and through 1: 2 is on level 2.
  TopologicalOrder t;
  ASSERT_TRUE(kahn_order(make_adjacency(3, {{0, 2}, {0, 1}, {1, 2}}), t));
  EXPECT_EQ(t.order, (std::vector<Vertex>{0, 1, 2}));
  EXPECT_EQ(t.level, (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(t.level_count, 3u);
}

TEST(SceneGraph, ACycleStopsTheOrderWhereItBegins) {
  // 3 → 0 → 1 ⇄ 2: 3 and 0 are ordered, 1 and 2 never become ready.
  TopologicalOrder t;
  t.order = {7, 7, 7, 7, 7};  // whatever a previous call left
  EXPECT_FALSE(kahn_order(make_adjacency(4, {{0, 1}, {1, 2}, {2, 1}, {3, 0}}), t));
  EXPECT_EQ(t.order, (std::vector<Vertex>{3, 0}));
  EXPECT_EQ(t.level_count, 2u);
  // Nothing at all is ready in a graph that is one cycle.
  EXPECT_FALSE(kahn_order(make_adjacency(2, {{0, 1}, {1, 0}}), t));
  EXPECT_TRUE(t.order.empty());
  EXPECT_EQ(t.level_count, 0u);
}

TEST(SceneGraph, ADeepChainNeedsNoRecursion) {
  // 0 → 1 → … → 199,999: one vertex per level.
  constexpr Vertex kN = 200000;
  std::vector<Edge> edges;
  for (Vertex v = 0; v + 1 < kN; ++v) edges.push_back({v, v + 1});
  TopologicalOrder t;
  ASSERT_TRUE(kahn_order(make_adjacency(kN, edges), t));
  EXPECT_EQ(t.level_count, kN);
  EXPECT_EQ(t.order.back(), kN - 1);
  EXPECT_EQ(t.level[kN - 1], kN - 1);
}

}  // namespace
}  // namespace niff2::scene
