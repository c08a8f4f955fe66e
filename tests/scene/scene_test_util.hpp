// Helpers the Scene tests share (file_graph_test.cpp, targets_test.cpp, dependencies_test.cpp,
// scene_test.cpp): a Scene's diagnostics by code, its nodes by list and index, their slots.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "niff2/scene.hpp"

namespace niff2::scene_test {

inline int count_code(const Scene& s, const std::string& code) {
  return static_cast<int>(std::count_if(s.diagnostics().begin(), s.diagnostics().end(),
                                        [&](const Diagnostic& d) { return d.code == code; }));
}

inline const Diagnostic* find_code(const Scene& s, const std::string& code) {
  for (const Diagnostic& d : s.diagnostics())
    if (d.code == code) return &d;
  return nullptr;
}

inline NodeId obj(const Scene& s, u32 i, std::size_t file = 0) {
  return s.find({file, NodeList::kObj, i});
}

inline NodeId id(const Scene& s, NodeList l, u32 i) {
  return s.find({0, l, i});
}

inline const ConstraintSlot& slot(const Scene& s, NodeId n, Constraint c) {
  return s.node(n).constraints[static_cast<std::size_t>(c)];
}

inline SlotState state(const Scene& s, NodeId n, Constraint c) {
  return s.node(n).constraints[static_cast<std::size_t>(c)].state;
}

inline std::vector<NodeId> order(const Scene& s) {
  return {s.order().begin(), s.order().end()};
}

}  // namespace niff2::scene_test
