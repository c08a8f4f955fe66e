#include "scene/cycle_breaking.hpp"

#include <algorithm>
#include <utility>

// Why the update after a removal is right. Let C be strongly connected and u → v the removed edge
// (u ≠ v), C' = C without it. In C' every vertex still reaches u and v still reaches every vertex
// (a simple path to u, or from v, never uses u → v). So C' is strongly connected iff u reaches v,
// which a search forward from u and backward from v, taking turns, decides; when it fails, the
// side that ran out first is a closed piece:
//   * backward from v ran out: B, the vertices that reach v, is the source component of C'; the
//     only edge from the rest R into B was u → v. Every x in R reaches u inside R, so R is
//     strongly connected iff u reaches, inside R, every vertex of R that an edge from B enters.
//   * forward from u ran out: F, what u reaches, is the sink component of C'; the only edge out
//     of F was u → v, v reaches all of R inside R, so R is strongly connected iff every vertex of
//     R with an edge into F reaches v inside R.
// The piece gets a new component id; the rest keeps its id, its member list (a superset, read
// through comp_) and its edge list by key (read on from where it was, skipping edges that are no
// longer inside). Only when the rest is not strongly connected is it decomposed again (Tarjan).

namespace niff2::scene {
namespace {

constexpr std::uint32_t kNoComponent = 0xffffffffu;
constexpr std::uint32_t kUnvisited = 0xffffffffu;

struct Component {
  std::vector<Vertex> members;      // a superset after pieces split off: filter by comp_
  std::vector<std::size_t> by_key;  // the removable edges inside, smallest key first
  std::size_t next = 0;             // by_key before `next` is removed or no longer inside
  std::size_t size = 0;             // the vertices whose comp_ is this component
};

// Compressed edge lists per vertex: edge ids start[v] .. start[v + 1).
struct EdgeLists {
  std::vector<std::size_t> start;
  std::vector<std::size_t> edge;
};

template <class End>
EdgeLists make_edge_lists(std::size_t n, std::span<const BreakableEdge> edges, End end) {
  EdgeLists lists;
  lists.start.assign(n + 1, 0);
  for (const BreakableEdge& e : edges) ++lists.start[end(e) + 1];
  for (std::size_t v = 0; v < n; ++v) lists.start[v + 1] += lists.start[v];
  lists.edge.resize(edges.size());
  std::vector<std::size_t> fill(lists.start.begin(), lists.start.end() - 1);
  for (std::size_t e = 0; e < edges.size(); ++e) lists.edge[fill[end(edges[e])]++] = e;
  return lists;
}

class Breaker {
 public:
  Breaker(std::size_t n, std::span<const BreakableEdge> edges)
      : edges_(edges),
        out_(make_edge_lists(n, edges, [](const BreakableEdge& e) { return e.from; })),
        in_(make_edge_lists(n, edges, [](const BreakableEdge& e) { return e.to; })),
        removed_(edges.size(), 0),
        comp_(n, 0),
        fwd_mark_(n, 0),
        bwd_mark_(n, 0),
        need_mark_(n, 0),
        seen_mark_(n, 0),
        index_(n, kUnvisited),
        low_(n, 0),
        on_stack_(n, 0) {}

  BreakResult run(const CycleBreakEvents& events) {
    // Component 0 is the whole graph; its decomposition gives the first round.
    comps_.push_back({});
    std::vector<Vertex> all(comp_.size());
    for (std::size_t v = 0; v < all.size(); ++v) all[v] = static_cast<Vertex>(v);
    std::vector<std::uint32_t> active, next;
    decompose(all, 0, active);
    std::sort(active.begin(), active.end(), [&](std::uint32_t a, std::uint32_t b) {
      return comps_[a].members.front() < comps_[b].members.front();
    });

    std::vector<std::size_t> picks;
    for (bool first_round = true; !active.empty(); first_round = false) {
      picks.clear();
      bool stuck = false, rebuild = false;
      for (const std::uint32_t id : active) {
        const std::size_t e = first_removable(id);
        if (first_round && events.first_round) events.first_round(comps_[id].members, e);
        picks.push_back(e);
        stuck = stuck || e == kNoEdge;
      }
      for (const std::size_t e : picks) {
        if (e == kNoEdge) continue;
        removed_[e] = 1;
        if (events.remove && events.remove(e)) rebuild = true;
      }
      if (stuck) return BreakResult::kStuck;
      if (rebuild) return BreakResult::kRebuild;
      next.clear();
      for (std::size_t i = 0; i < active.size(); ++i) update(active[i], picks[i], next);
      active.swap(next);
    }
    return BreakResult::kAcyclic;
  }

 private:
  bool inside(std::size_t e, std::uint32_t id) const {
    return !removed_[e] && comp_[edges_[e].from] == id && comp_[edges_[e].to] == id;
  }

  std::size_t first_removable(std::uint32_t id) {
    Component& c = comps_[id];
    for (; c.next < c.by_key.size(); ++c.next)
      if (inside(c.by_key[c.next], id)) return c.by_key[c.next];
    return kNoEdge;
  }

  bool has_self_loop(Vertex v) const {
    for (std::size_t p = out_.start[v]; p < out_.start[v + 1]; ++p)
      if (!removed_[out_.edge[p]] && edges_[out_.edge[p]].to == v) return true;
    return false;
  }

  // A component of one vertex is cyclic when a self-loop is left; a larger one always is.
  void keep_if_cyclic(std::uint32_t id, Vertex any_member, std::vector<std::uint32_t>& active) {
    if (comps_[id].size > 1 || has_self_loop(any_member)) {
      active.push_back(id);
    } else {
      comp_[any_member] = kNoComponent;
    }
  }

  std::uint32_t new_component(std::vector<Vertex> members) {
    const auto id = static_cast<std::uint32_t>(comps_.size());
    for (const Vertex m : members) comp_[m] = id;
    Component c;
    c.size = members.size();
    for (const Vertex m : members)
      for (std::size_t p = out_.start[m]; p < out_.start[m + 1]; ++p) {
        const std::size_t e = out_.edge[p];
        if (edges_[e].key != kUnbreakable && inside(e, id)) c.by_key.push_back(e);
      }
    std::sort(c.by_key.begin(), c.by_key.end(), [&](std::size_t a, std::size_t b) {
      return std::pair{edges_[a].key, a} < std::pair{edges_[b].key, b};
    });
    c.members = std::move(members);
    comps_.push_back(std::move(c));
    return id;
  }

  // Tarjan's SCCs, iteratively, of the vertices whose comp_ is `id`, over the edges left between
  // them. Cyclic components get new ids (pushed to `active`); the others leave the breaking.
  void decompose(std::span<const Vertex> vertices, std::uint32_t id,
                 std::vector<std::uint32_t>& active) {
    std::vector<Vertex> stack, visited;
    std::vector<std::pair<Vertex, std::size_t>> calls;  // a vertex, its next out-edge position
    std::uint32_t next_index = 0;
    auto enter = [&](Vertex w) {
      index_[w] = low_[w] = next_index++;
      stack.push_back(w);
      on_stack_[w] = 1;
      visited.push_back(w);
      calls.emplace_back(w, out_.start[w]);
    };
    for (const Vertex root : vertices) {
      if (comp_[root] != id || index_[root] != kUnvisited) continue;
      enter(root);
      while (!calls.empty()) {
        auto& [v, pos] = calls.back();
        if (pos < out_.start[v + 1]) {
          const std::size_t e = out_.edge[pos++];
          const Vertex w = edges_[e].to;
          if (removed_[e] || comp_[w] != id) continue;  // finished components were relabelled
          if (index_[w] == kUnvisited) {
            enter(w);  // invalidates v and pos; the loop re-reads them
          } else if (on_stack_[w]) {
            low_[v] = std::min(low_[v], index_[w]);
          }
          continue;
        }
        const Vertex done = v;
        calls.pop_back();
        if (!calls.empty())
          low_[calls.back().first] = std::min(low_[calls.back().first], low_[done]);
        if (low_[done] != index_[done]) continue;
        std::vector<Vertex> members;
        Vertex w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack_[w] = 0;
          members.push_back(w);
        } while (w != done);
        if (members.size() > 1 || has_self_loop(done)) {
          std::sort(members.begin(), members.end());
          active.push_back(new_component(std::move(members)));
        } else {
          comp_[done] = kNoComponent;
        }
      }
    }
    for (const Vertex v : visited) index_[v] = kUnvisited;
  }

  // Component `id` lost edge e this round: find what it is now (see the top of this file).
  void update(std::uint32_t id, std::size_t e, std::vector<std::uint32_t>& active) {
    const Vertex u = edges_[e].from, v = edges_[e].to;
    if (u == v) {
      keep_if_cyclic(id, u, active);
      return;
    }
    ++stamp_;
    std::vector<Vertex> fwd{u}, bwd{v};
    fwd_mark_[u] = stamp_;
    bwd_mark_[v] = stamp_;
    for (std::size_t fi = 0, bi = 0;;) {
      if (fi == fwd.size()) return split(id, fwd, /*sink=*/true, v, active);
      if (bi == bwd.size()) return split(id, bwd, /*sink=*/false, u, active);
      const Vertex x = fwd[fi++];
      for (std::size_t p = out_.start[x]; p < out_.start[x + 1]; ++p) {
        const std::size_t f = out_.edge[p];
        const Vertex w = edges_[f].to;
        if (removed_[f] || comp_[w] != id || fwd_mark_[w] == stamp_) continue;
        if (bwd_mark_[w] == stamp_) return active.push_back(id);  // u reaches v: unchanged
        fwd_mark_[w] = stamp_;
        fwd.push_back(w);
      }
      const Vertex y = bwd[bi++];
      for (std::size_t p = in_.start[y]; p < in_.start[y + 1]; ++p) {
        const std::size_t f = in_.edge[p];
        const Vertex w = edges_[f].from;
        if (removed_[f] || comp_[w] != id || bwd_mark_[w] == stamp_) continue;
        if (fwd_mark_[w] == stamp_) return active.push_back(id);
        bwd_mark_[w] = stamp_;
        bwd.push_back(w);
      }
    }
  }

  // `piece` is closed: the sink component (what u reaches) or the source component (what reaches
  // v). `start` is the rest's end of the removed edge: v for a sink piece, u for a source piece.
  void split(std::uint32_t id, std::vector<Vertex>& piece, bool sink, Vertex start,
             std::vector<std::uint32_t>& active) {
    const std::vector<std::uint32_t>& piece_mark = sink ? fwd_mark_ : bwd_mark_;
    // The rest's vertices the piece connects to: tails of edges into a sink piece, heads of
    // edges out of a source piece.
    ++check_stamp_;
    std::size_t needed = 0;
    const EdgeLists& across = sink ? in_ : out_;
    for (const Vertex q : piece)
      for (std::size_t p = across.start[q]; p < across.start[q + 1]; ++p) {
        const std::size_t f = across.edge[p];
        const Vertex w = sink ? edges_[f].from : edges_[f].to;
        if (removed_[f] || comp_[w] != id || piece_mark[w] == stamp_) continue;
        if (need_mark_[w] != check_stamp_) {
          need_mark_[w] = check_stamp_;
          ++needed;
        }
      }
    const std::size_t rest_size = comps_[id].size - piece.size();
    std::sort(piece.begin(), piece.end());
    const std::uint32_t piece_id = new_component(std::move(piece));
    keep_if_cyclic(piece_id, comps_[piece_id].members.front(), active);
    comps_[id].size = rest_size;
    if (rest_size == 1) return keep_if_cyclic(id, start, active);

    // Is the rest still strongly connected? Search from `start` (backward for a sink piece,
    // forward for a source piece) until every needed vertex is seen.
    std::vector<Vertex> queue{start};
    seen_mark_[start] = check_stamp_;
    if (need_mark_[start] == check_stamp_) --needed;
    const EdgeLists& walk = sink ? in_ : out_;
    for (std::size_t qi = 0; needed > 0 && qi < queue.size(); ++qi) {
      const Vertex x = queue[qi];
      for (std::size_t p = walk.start[x]; p < walk.start[x + 1] && needed > 0; ++p) {
        const std::size_t f = walk.edge[p];
        const Vertex w = sink ? edges_[f].from : edges_[f].to;
        if (removed_[f] || comp_[w] != id || seen_mark_[w] == check_stamp_) continue;
        seen_mark_[w] = check_stamp_;
        if (need_mark_[w] == check_stamp_) --needed;
        queue.push_back(w);
      }
    }
    if (needed == 0) return active.push_back(id);
    std::vector<Vertex> rest;
    rest.reserve(rest_size);
    for (const Vertex m : comps_[id].members)
      if (comp_[m] == id) rest.push_back(m);
    decompose(rest, id, active);
  }

  std::span<const BreakableEdge> edges_;
  EdgeLists out_, in_;
  std::vector<char> removed_;
  std::vector<std::uint32_t> comp_;
  std::vector<Component> comps_;
  // Search marks: a vertex is marked when its entry equals the current stamp.
  std::vector<std::uint32_t> fwd_mark_, bwd_mark_, need_mark_, seen_mark_;
  std::uint32_t stamp_ = 0, check_stamp_ = 0;
  // Tarjan's per-vertex state, reset after each decomposition for the vertices it visited.
  std::vector<std::uint32_t> index_, low_;
  std::vector<char> on_stack_;
};

}  // namespace

BreakResult break_cycles(std::size_t vertex_count, std::span<const BreakableEdge> edges,
                         const CycleBreakEvents& events) {
  return Breaker(vertex_count, edges).run(events);
}

}  // namespace niff2::scene
