// The steps of compile after the per-node ones (local_spec, roles): each fills its part of the
// Layout and ClipData, in the order compile.cpp runs them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "compile/clip_data.hpp"
#include "compile/local_spec.hpp"
#include "compile/record_writer.hpp"
#include "compile/roles.hpp"
#include "niff2/scene.hpp"

namespace niff2::compiler {

// Which slot holds which node, and each node's LocalSpec.
struct SlotAssignment {
  std::vector<LocalSpec> spec;       // per node
  std::vector<std::uint32_t> slot;   // per node
  std::vector<NodeId> node_of_slot;  // per slot
};

// slots.cpp: one slot per node, nodes with the same inputs neighbours; the layout's counts.
SlotAssignment assign_slots(const Scene& scene, Layout& layout);

// sections.cpp: every track each slot's roles need, in sections of consecutive slots, and the
// record tables; then the runs of slots that share one rotation kernel call.
// Each role's track class: its cubic class, or under kKeys and kQuantisedKeys its key class when
// every one of its tracks can be key records (one class a role, so that a role's runs of slots
// are runs of tracks of one class; kQuantisedKeys then quantises some of them, quantise.hpp).
std::array<TrackClass, kRoleCount> role_track_classes(const SlotAssignment& slots, RecordForm form);
void build_sections(const Scene& scene, const SlotAssignment& slots, RecordForm form,
                    SplitBudget& budget, Layout& layout, ClipData& data);
void build_rotations(const SlotAssignment& slots, Layout& layout);

// schedule.cpp: the hierarchy levels (batched and special nodes), then the IK chains' wiring.
void build_schedule(const Scene& scene, const SlotAssignment& slots, Layout& layout);
void build_chains(const Scene& scene, const SlotAssignment& slots, Layout& layout, ClipData& data);
// kStateUnread on the batched nodes whose state no node reads (after the schedule and chains).
void mark_unread_states(Layout& layout);

// clip_stats.cpp: key record bytes of every AnimGroup a node uses, each group counted once; and
// the clip's figures once every table is built.
std::size_t scene_key_record_bytes(const Scene& scene);
ClipStats clip_stats(const Layout& layout, const ClipData& data, std::size_t key_record_bytes,
                     const SplitBudget& budget);

}  // namespace niff2::compiler
