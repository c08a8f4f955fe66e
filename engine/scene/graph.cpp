#include "scene/graph.hpp"

#include <algorithm>
#include <functional>
#include <queue>

namespace niff2::scene {

Adjacency make_adjacency(std::size_t vertex_count, const std::vector<Edge>& edges) {
  Adjacency g;
  g.start.assign(vertex_count + 1, 0);
  for (const Edge& e : edges) ++g.start[e.first + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) g.start[v + 1] += g.start[v];
  g.target.resize(edges.size());
  std::vector<std::size_t> fill(g.start.begin(), g.start.end() - 1);
  for (const Edge& e : edges) g.target[fill[e.first]++] = e.second;
  return g;
}

bool kahn_order(const Adjacency& graph, TopologicalOrder& out) {
  const std::size_t n = graph.start.size() - 1;
  std::vector<std::uint32_t> indegree(n, 0);
  for (Vertex w : graph.target) ++indegree[w];
  std::priority_queue<Vertex, std::vector<Vertex>, std::greater<Vertex>> ready;
  for (Vertex v = 0; v < n; ++v)
    if (indegree[v] == 0) ready.push(v);
  out.order.clear();
  out.order.reserve(n);
  out.level.assign(n, 0);
  out.level_count = 0;
  while (!ready.empty()) {
    const Vertex v = ready.top();
    ready.pop();
    out.order.push_back(v);
    out.level_count = std::max(out.level_count, out.level[v] + 1);
    for (std::size_t p = graph.start[v]; p < graph.start[v + 1]; ++p) {
      const Vertex w = graph.target[p];
      out.level[w] = std::max(out.level[w], out.level[v] + 1);
      if (--indegree[w] == 0) ready.push(w);
    }
  }
  return out.order.size() == n;
}

}  // namespace niff2::scene
