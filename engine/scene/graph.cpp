#include "scene/graph.hpp"

#include <algorithm>
#include <functional>
#include <queue>

namespace niff2::scene_detail {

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

std::vector<std::vector<Vertex>> cyclic_components(const Adjacency& graph) {
  const std::size_t n = graph.start.size() - 1;
  constexpr std::uint32_t kUnvisited = 0xffffffffu;
  std::vector<std::uint32_t> index(n, kUnvisited), low(n, 0);
  std::vector<char> on_stack(n, 0);
  std::vector<Vertex> stack;
  // The explicit call stack: a vertex and the position of the next successor to look at.
  std::vector<std::pair<Vertex, std::size_t>> calls;
  std::vector<std::vector<Vertex>> result;
  std::uint32_t next_index = 0;

  for (Vertex root = 0; root < n; ++root) {
    if (index[root] != kUnvisited) continue;
    calls.emplace_back(root, graph.start[root]);
    index[root] = low[root] = next_index++;
    stack.push_back(root);
    on_stack[root] = 1;
    while (!calls.empty()) {
      auto& [v, pos] = calls.back();
      if (pos < graph.start[v + 1]) {
        const Vertex w = graph.target[pos++];
        if (index[w] == kUnvisited) {
          index[w] = low[w] = next_index++;
          stack.push_back(w);
          on_stack[w] = 1;
          calls.emplace_back(w, graph.start[w]);  // invalidates v and pos; the loop re-reads
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      // Every successor of v is done.
      const Vertex done = v;
      calls.pop_back();
      if (!calls.empty()) {
        const Vertex caller = calls.back().first;
        low[caller] = std::min(low[caller], low[done]);
      }
      if (low[done] != index[done]) continue;
      std::vector<Vertex> component;
      Vertex w;
      do {
        w = stack.back();
        stack.pop_back();
        on_stack[w] = 0;
        component.push_back(w);
      } while (w != done);
      bool cyclic = component.size() > 1;
      if (!cyclic)
        for (std::size_t p = graph.start[done]; p < graph.start[done + 1]; ++p)
          if (graph.target[p] == done) cyclic = true;
      if (cyclic) {
        std::sort(component.begin(), component.end());
        result.push_back(std::move(component));
      }
    }
  }
  std::sort(result.begin(), result.end(),
            [](const auto& a, const auto& b) { return a.front() < b.front(); });
  return result;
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

}  // namespace niff2::scene_detail
