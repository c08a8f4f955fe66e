// Step 5 of compile: slots (compile_steps.hpp).
//
// Invariant: slots are a permutation of the nodes, sorted so that nodes with the same inputs
// (file, source, merge, rotation kind and order, flags) are neighbours: one section and one
// rotation kernel call serve each run. The hierarchy pass does not care where a slot is.
#include <algorithm>
#include <tuple>

#include "compile/compile_steps.hpp"

namespace niff2::compiler {

SlotAssignment assign_slots(const Scene& scene, Layout& layout) {
  const std::size_t n = scene.nodes().size();
  SlotAssignment slots;
  slots.spec.resize(n);
  for (NodeId v = 0; v < n; ++v) slots.spec[v] = node_spec(scene.node(v));
  slots.node_of_slot.resize(n);
  for (NodeId v = 0; v < n; ++v) slots.node_of_slot[v] = v;
  auto key = [&](NodeId v) {
    const LocalSpec& s = slots.spec[v];
    return std::make_tuple(scene.node(v).ref.file, static_cast<int>(s.source),
                           static_cast<int>(s.merge), static_cast<int>(s.rotation), s.euler_order,
                           (s.flags & kHasTranslation) ? 0 : 1, (s.flags & kHasUniqueScale) ? 0 : 1,
                           (s.flags & kHasClassicalScale) ? 0 : 1, v);
  };
  std::sort(slots.node_of_slot.begin(), slots.node_of_slot.end(),
            [&](NodeId a, NodeId b) { return key(a) < key(b); });
  slots.slot.resize(n);
  for (std::uint32_t s = 0; s < n; ++s) slots.slot[slots.node_of_slot[s]] = s;
  layout.node_count = static_cast<std::uint32_t>(n);
  layout.slot_count = static_cast<std::uint32_t>(n);
  layout.padded_slots = static_cast<std::uint32_t>(
      std::max<std::size_t>(kSlotPadding, (n + kSlotPadding - 1) / kSlotPadding * kSlotPadding));
  layout.file_count = static_cast<std::uint32_t>(scene.file_count());
  return slots;
}

}  // namespace niff2::compiler
