// SEMANTICS.md §5 cycle breaking at the graph level: the incremental breaker of
// scene/cycle_breaking.cpp against the rule read literally (every round, find the strongly
// connected components from scratch, remove the smallest-key edge inside each cyclic one), on
// random graphs and on shapes that split components in every way the breaker distinguishes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "scene/cycle_breaking.hpp"

namespace {

using niff2::scene::break_cycles;
using niff2::scene::BreakableEdge;
using niff2::scene::BreakResult;
using niff2::scene::CycleBreakEvents;
using niff2::scene::kNoEdge;
using niff2::scene::kUnbreakable;
using niff2::scene::Vertex;

struct Outcome {
  std::vector<std::vector<Vertex>> first_components;  // members ascending, by first member
  std::vector<std::size_t> first_picks;
  std::set<std::size_t> removed;
  BreakResult result = BreakResult::kAcyclic;
};

// The literal rule, with components from reachability (no Tarjan): v and w share a component
// when each reaches the other.
Outcome literal_rule(std::size_t n, const std::vector<BreakableEdge>& edges) {
  Outcome out;
  std::vector<char> removed(edges.size(), 0);
  for (bool first = true;; first = false) {
    std::vector<std::vector<char>> reach(n, std::vector<char>(n, 0));
    for (std::size_t s = 0; s < n; ++s) {
      std::vector<std::size_t> queue{s};
      reach[s][s] = 1;
      for (std::size_t qi = 0; qi < queue.size(); ++qi)
        for (std::size_t e = 0; e < edges.size(); ++e)
          if (!removed[e] && edges[e].from == queue[qi] && !reach[s][edges[e].to]) {
            reach[s][edges[e].to] = 1;
            queue.push_back(edges[e].to);
          }
    }
    std::vector<int> comp(n, -1);
    std::vector<std::vector<Vertex>> components;
    for (std::size_t v = 0; v < n; ++v) {
      if (comp[v] >= 0) continue;
      std::vector<Vertex> members;
      for (std::size_t w = v; w < n; ++w)
        if (reach[v][w] && reach[w][v]) {
          comp[w] = static_cast<int>(components.size());
          members.push_back(static_cast<Vertex>(w));
        }
      components.push_back(members);
    }
    bool any = false, stuck = false;
    std::vector<std::size_t> picks;
    for (std::size_t c = 0; c < components.size(); ++c) {
      bool cyclic = components[c].size() > 1;
      std::size_t pick = kNoEdge;
      for (std::size_t e = 0; e < edges.size(); ++e) {
        if (removed[e] || comp[edges[e].from] != static_cast<int>(c) ||
            comp[edges[e].to] != static_cast<int>(c))
          continue;
        if (edges[e].from == edges[e].to) cyclic = true;
        if (edges[e].key != kUnbreakable && (pick == kNoEdge || edges[e].key < edges[pick].key))
          pick = e;
      }
      if (!cyclic) continue;
      any = true;
      if (first) {
        out.first_components.push_back(components[c]);
        out.first_picks.push_back(pick);
      }
      if (pick == kNoEdge) stuck = true;
      picks.push_back(pick);
    }
    if (!any) return out;
    for (std::size_t e : picks)
      if (e != kNoEdge) {
        removed[e] = 1;
        out.removed.insert(e);
      }
    if (stuck) {
      out.result = BreakResult::kStuck;
      return out;
    }
  }
}

Outcome breaker(std::size_t n, const std::vector<BreakableEdge>& edges) {
  Outcome out;
  CycleBreakEvents events;
  events.first_round = [&](std::span<const Vertex> members, std::size_t removed) {
    out.first_components.emplace_back(members.begin(), members.end());
    out.first_picks.push_back(removed);
  };
  events.remove = [&](std::size_t e) {
    EXPECT_TRUE(out.removed.insert(e).second) << "edge " << e << " removed twice";
    return false;
  };
  out.result = break_cycles(n, edges, events);
  return out;
}

void expect_same(std::size_t n, const std::vector<BreakableEdge>& edges, const char* what) {
  const Outcome want = literal_rule(n, edges);
  const Outcome got = breaker(n, edges);
  EXPECT_EQ(got.first_components, want.first_components) << what;
  EXPECT_EQ(got.first_picks, want.first_picks) << what;
  EXPECT_EQ(got.removed, want.removed) << what;
  EXPECT_EQ(got.result, want.result) << what;
}

// Unique keys in a random order; a few unbreakable edges, only from lower to higher vertices
// (like a hierarchy: never a cycle of their own).
std::vector<BreakableEdge> random_graph(std::mt19937& rng, std::size_t n, std::size_t m) {
  std::vector<BreakableEdge> edges;
  std::uniform_int_distribution<Vertex> vertex(0, static_cast<Vertex>(n - 1));
  std::vector<std::uint64_t> keys(m);
  std::iota(keys.begin(), keys.end(), 0);
  std::shuffle(keys.begin(), keys.end(), rng);
  for (std::size_t i = 0; i < m; ++i) {
    BreakableEdge e{vertex(rng), vertex(rng), keys[i] * 7 + 3};
    if (rng() % 5 == 0 && e.from < e.to) e.key = kUnbreakable;
    edges.push_back(e);
  }
  return edges;
}

TEST(SceneCycleBreaking, MatchesTheLiteralRuleOnRandomGraphs) {
  std::mt19937 rng(20261213);
  for (int trial = 0; trial < 4000; ++trial) {
    const std::size_t n = 1 + rng() % 14;
    const std::size_t m = rng() % (3 * n + 1);
    const auto edges = random_graph(rng, n, m);
    expect_same(n, edges, ("trial " + std::to_string(trial)).c_str());
    if (HasFailure()) return;
  }
}

TEST(SceneCycleBreaking, MatchesTheLiteralRuleOnDenseGraphs) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    const std::size_t n = 2 + rng() % 9;
    const auto edges = random_graph(rng, n, n * n);
    expect_same(n, edges, ("trial " + std::to_string(trial)).c_str());
    if (HasFailure()) return;
  }
}

// Obj[i] constrained to Obj[i+1] (key i) and to Obj[i-1]: every break peels one vertex off the
// source end and leaves the rest one component, n - 1 breaks.
TEST(SceneCycleBreaking, LadderTakesOneBreakPerRung) {
  const std::size_t n = 40;
  std::vector<BreakableEdge> edges;
  for (Vertex i = 0; i + 1 < n; ++i) {
    edges.push_back({i + 1, i, 2 * std::uint64_t{i}});      // i's first slot targets i + 1
    edges.push_back({i, i + 1, 2 * std::uint64_t{i} + 3});  // i + 1's second slot targets i
  }
  expect_same(n, edges, "ladder");
  EXPECT_EQ(breaker(n, edges).removed.size(), n - 1);
}

// Removing an edge that splits the sink end, and rests that are not strongly connected.
TEST(SceneCycleBreaking, SplitsAtEitherEndAndDecomposesTheRest) {
  // Two triangles joined both ways through vertex 0: breaking 0's edge leaves two components.
  const std::vector<BreakableEdge> bowtie{{1, 0, 0},  {0, 2, 10}, {2, 1, 11},
                                          {3, 0, 12}, {0, 4, 13}, {4, 3, 14}};
  expect_same(5, bowtie, "bowtie");
  // A self-loop inside a larger component, and a vertex with two self-loops.
  const std::vector<BreakableEdge> loops{{0, 0, 0}, {0, 1, 5}, {1, 0, 6}, {2, 2, 1}, {2, 2, 2}};
  expect_same(3, loops, "self-loops");
  // A cycle held only by unbreakable edges and one breakable edge.
  const std::vector<BreakableEdge> held{{0, 1, kUnbreakable}, {1, 2, kUnbreakable}, {2, 0, 4}};
  expect_same(3, held, "held");
}

TEST(SceneCycleBreaking, ReportsAStuckComponent) {
  const std::vector<BreakableEdge> edges{{0, 1, kUnbreakable}, {1, 0, kUnbreakable}, {2, 2, 0}};
  const Outcome got = breaker(3, edges);
  EXPECT_EQ(got.result, BreakResult::kStuck);
  expect_same(3, edges, "stuck");
}

}  // namespace
