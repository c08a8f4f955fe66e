// Graph algorithms the Scene's schedule needs (SEMANTICS.md §5), on plain integer node ids.
// Every one is iterative: a 100,000-node chain must not overflow the stack. Cycle breaking,
// with its own strongly connected components, is in scene/cycle_breaking.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace niff2::scene {

using Vertex = std::uint32_t;
using Edge = std::pair<Vertex, Vertex>;  // from → to

// Compressed adjacency: the successors of v are target[start[v] .. start[v + 1]).
struct Adjacency {
  std::vector<std::size_t> start;
  std::vector<Vertex> target;
};
// Successors keep the order the edges come in.
Adjacency make_adjacency(std::size_t vertex_count, const std::vector<Edge>& edges);

// Kahn's topological sort; among the vertices ready at any step the smallest id goes first.
// level[v] is the longest path to v from a vertex with no predecessor. Returns false (and a
// partial order) when the graph has a cycle.
struct TopologicalOrder {
  std::vector<Vertex> order;
  std::vector<std::uint32_t> level;
  std::uint32_t level_count = 0;
};
bool kahn_order(const Adjacency& graph, TopologicalOrder& out);

}  // namespace niff2::scene
