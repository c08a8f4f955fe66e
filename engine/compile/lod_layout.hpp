// Level of detail in the compiled clip (docs/lod.md): the camera-distance bands of a Scene
// (Layout::lod, a compile step) and the reduced Layout that evaluates one band's nodes only.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "compile/clip_data.hpp"
#include "niff2/scene.hpp"

namespace niff2::compiler {

// The scene's bands: lod_distances() as bounds, each band's lod_active_nodes() (at its lowest
// distance, -inf for band 0), consecutive equal bands merged. Empty without LOD links.
LodTable lod_table(const Scene& scene);

// One band of a Layout, as a block evaluates it: the same slots, node count, files and
// track_count (so cursors, segment caches and scratch are those of the full layout), with the
// sections, rotation runs, batched and special nodes and levels of inactive nodes left out
// (sections and rotation runs split where an inactive slot interrupts them, empty levels
// dropped); the chains are kept whole. Only active nodes' world matrices are written.
struct ReducedLayout {
  std::shared_ptr<const Layout> layout;
  std::vector<std::uint8_t> written;  // per node: 1 where the block writes its matrix
  std::uint32_t active_nodes = 0;
};

// `active`: one flag a node (Scene::nodes() order), closed under what the layout's nodes read
// (parents, constraint targets, billboard links, the chains of IK nodes); lod_active_nodes()
// sets are. Throws std::logic_error for a set that is not (an active node that reads an inactive
// one) or of the wrong size.
ReducedLayout reduce_layout(const Layout& full, std::span<const std::uint8_t> active);

// The closure reduce_layout requires, checked without building the reduced layout (the loader's
// check of a file's bands, compile/clip_file.cpp): the first active node, in evaluation order,
// that reads an inactive one, or none. `active`: one flag a node; `slot_on`: room for
// full.padded_slots + 1 flags. The layout's slots, targets and chain indices are in range.
struct LodGap {
  std::uint32_t node = 0;
  const char* what = "";  // what it reads: "the state", "a constraint target", ...
};
std::optional<LodGap> lod_gap(const Layout& full, std::span<const std::uint8_t> active,
                              std::span<std::uint8_t> slot_on);

// Whether lod_gap finds nothing in any of `bands` sets of flags (`active`: bands × node_count,
// band after band), all in one pass over the layout: each node's and slot's flags of 64 bands
// as the bits of a word (`node_bits`: room for node_count words, `slot_bits`: padded_slots + 1).
// The loader's success path; where it fails, lod_gap band by band says which node and why.
bool lod_bands_closed(const Layout& full, std::span<const std::uint8_t> active, std::size_t bands,
                      std::span<std::uint64_t> node_bits, std::span<std::uint64_t> slot_bits);

}  // namespace niff2::compiler
