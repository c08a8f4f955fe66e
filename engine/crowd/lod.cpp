// Level of detail in the Crowd (lod.hpp, docs/lod.md).
#include "crowd/lod.hpp"

#include <span>

namespace niff2::crowd {

std::int32_t GroupLod::select(const compiler::Layout& layout, double distance) {
  const compiler::LodTable& t = layout.lod;
  if (t.bounds.empty()) return -1;
  const std::size_t b = t.band(distance);
  if (t.full[b] != 0) return -1;
  if (bands.size() < t.band_count()) bands.resize(t.band_count());
  if (!bands[b]) {
    const std::span<const std::uint8_t> active(t.active.data() + b * layout.node_count,
                                               layout.node_count);
    bands[b] =
        std::make_unique<const compiler::ReducedLayout>(compiler::reduce_layout(layout, active));
  }
  return static_cast<std::int32_t>(b);
}

std::size_t GroupLod::bytes() const {
  std::size_t n = bands.size() * sizeof(bands[0]);
  for (const auto& b : bands)
    if (b) n += sizeof(*b) + b->layout->bytes() + b->written.size();
  return n;
}

}  // namespace niff2::crowd
