// Cycle breaking of SEMANTICS.md §5, in time close to linear in the graph for the files that need
// many breaks (a constraint "ladder" of n nodes needs n - 1), where recomputing every strongly
// connected component after every break would be quadratic.
//
// The rule, in rounds: every cyclic strongly connected component (SCC) removes its removable edge
// with the smallest key; then the SCCs of what is left are found and the next round begins, until
// no cycle is left. Removing an edge only splits components, so after a round each component is
// updated on its own: a search from the removed edge's ends either finds the component still
// strongly connected, or finds the closed piece that split off at the source or the sink end;
// whether the rest is still one component is decided by a search for the few vertices the piece
// connected (see cycle_breaking.cpp). Only when that fails is the rest decomposed again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "scene/graph.hpp"

namespace niff2::scene {

struct BreakableEdge {
  Vertex from = 0;
  Vertex to = 0;
  std::uint64_t key = 0;  // smaller keys are removed first; kUnbreakable is never removed
};
inline constexpr std::uint64_t kUnbreakable = ~std::uint64_t{0};
inline constexpr std::size_t kNoEdge = static_cast<std::size_t>(-1);

struct CycleBreakEvents {
  // Once per cyclic component of the graph as given (the first round), members ascending,
  // components in order of their first member, with the edge removed from it (kNoEdge if none).
  std::function<void(std::span<const Vertex> members, std::size_t removed)> first_round;
  // Every removed edge. Returns true when the removal changes the graph's other edges: the round
  // is finished, and break_cycles returns kRebuild for the caller to rebuild the edges and call
  // again.
  std::function<bool(std::size_t edge)> remove;
};

enum class BreakResult {
  kAcyclic,  // no cycle is left
  kRebuild,  // a removal changed the edges (CycleBreakEvents::remove returned true)
  kStuck,    // a cyclic component has no removable edge
};

BreakResult break_cycles(std::size_t vertex_count, std::span<const BreakableEdge> edges,
                         const CycleBreakEvents& events);

}  // namespace niff2::scene
