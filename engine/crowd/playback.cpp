// Block evaluation (playback.hpp): tracks (every lane, into the block's planes), rotation kernels,
// then the schedule level by level: one batched SIMD hierarchy pass per level, then its special
// nodes (constraints, billboards, IK, root/parent frames), each in one double-precision SIMD call
// over the lanes (special_nodes.hpp). Baseline TU.
#include "crowd/playback.hpp"

#include "crowd/palette.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstring>

namespace niff2::crowd {

// ---- scratch ------------------------------------------------------------------------------------

bool ScratchData::fits(const Layout& layout, bool blending) const {
  return layout.padded_slots <= padded_slots && layout.node_count <= nodes &&
         layout.chains.size() <= chains && layout.file_count <= files &&
         (!blending || blend_buffers);
}

void ScratchData::ensure(const Layout& layout, bool blending) {
  if (fits(layout, blending)) return;
  blend_buffers = blend_buffers || blending;  // sized below, with every other buffer
  padded_slots = std::max(padded_slots, layout.padded_slots);
  nodes = std::max(nodes, layout.node_count);
  chains = std::max(chains, static_cast<std::uint32_t>(layout.chains.size()));
  files = std::max(files, layout.file_count);
  const std::size_t sp = padded_slots;
  const std::size_t pitch = plane_slots(padded_slots);
  block_in.assign(kInputPlanes * pitch * kBlockLanes, 0.0f);
  rot.assign(kRotationPlanes * pitch * kBlockLanes, 0.0f);
  state.assign((sp + 1) * kStateFloats * kBlockLanes, 0.0f);
  dummy_world.assign(static_cast<std::size_t>(nodes) * 16, 0.0f);
  staging.assign(staged_floats(nodes) * kBlockLanes, 0.0f);
  chain_scratch.assign(static_cast<std::size_t>(chains) * detail::kChainDoubles * kBlockLanes, 0.0);
  file_times.assign(static_cast<std::size_t>(files) * kBlockLanes * kMaxLayers, 0.0);
  lane_times.assign(static_cast<std::size_t>(files) * kBlockLanes, 0.0f);
  if (blend_buffers) {  // once a blended block has run, then at every growth
    layer_in.assign((kMaxLayers - 1) * block_in.size(), 0.0f);
    layer_rot.assign((kMaxLayers - 1) * rot.size(), 0.0f);
    weights.assign(2 * kMaxLayers * sp * kBlockLanes, 0.0f);
    references.assign((kMaxLayers - 1) * kReferenceValues * sp * kBlockLanes, 0.0f);
  }
}

std::size_t ScratchData::bytes() const {
  return (block_in.size() + rot.size() + state.size() + dummy_world.size() + staging.size() +
          lane_times.size() + layer_in.size() + layer_rot.size() + weights.size() +
          references.size()) *
             sizeof(float) +
         (chain_scratch.size() + file_times.size()) * sizeof(double);
}

// ---- helpers ------------------------------------------------------------------------------------

std::size_t segment_cache_floats(const Layout& layout) {
  std::size_t n = 0;
  for (int c = 0; c < kTrackClassCount; ++c)
    n += static_cast<std::size_t>(layout.track_count[c]) *
         static_cast<std::size_t>(kBoundFields + value_fields(static_cast<TrackClass>(c))) *
         kBlockLanes;
  return n;
}

void reset_cursors(const ClipData& clip, std::int32_t* cursors) {
  std::size_t at = 0;
  for (int c = 0; c < kTrackClassCount; ++c)
    for (const TrackSpan& span : clip.tracks[c].spans)  // a key class's cursor: record 0
      cursors[at++] = class_keys(static_cast<TrackClass>(c)) ? 0 : span.first;
}

float sample_time(double t) {
  if (!(t > -1e30)) return -1e30f;  // NaN too: like t <= k_0 (reference segment_index)
  if (t > 1e30) return 1e30f;
  float f = static_cast<float>(t);
  if (static_cast<double>(f) > t) f = std::nextafter(f, -INFINITY);
  return f;
}

namespace {

// n floats (a multiple of 4) from 64-byte aligned src to 16-byte aligned dst with non-temporal
// stores (stream_fence() after the last), in address order, so the write-combining buffers fill
// whole lines. Memory moves only: the bits are the same on every ISA.
void stream_copy(const float* src, float* dst, std::size_t n) {
#if defined(__SSE2__)
  for (std::size_t i = 0; i < n; i += 4) _mm_stream_ps(dst + i, _mm_load_ps(src + i));
#else
  std::memcpy(dst, src, n * sizeof(float));
#endif
}

// Orders the non-temporal stores before the call returns (once a block, after every lane's copy).
void stream_fence() {
#if defined(__SSE2__)
  _mm_sfence();
#endif
}

class Block {
 public:
  Block(const Layout& layout, const LaneJob* lanes, std::uint32_t lane_count, ScratchData& scratch,
        const simd::Implementation& kernels, WorldWrite write, float* cache)
      : layout_(layout),
        lanes_(lanes),
        lane_count_(lane_count),
        scratch_(scratch),
        kernels_(kernels),
        plane_slots_(plane_slots(layout.padded_slots)),
        write_(write),
        cache_(cache) {}

  // Lane 0's local values (tracks and rotations, no blend) at every slot into `out`
  // (additive_reference's planes).
  void locals(float* out) {
    TrackJob job = lanes_[0].layer[0];
    tracks(&job, scratch_.block_in.data(), nullptr);
    rotations(scratch_.block_in.data(), scratch_.rot.data());
    const std::size_t slots = layout_.slot_count;
    for (std::uint32_t slot = 0; slot < layout_.slot_count; ++slot) {
      for (int i = 0; i < 3; ++i) {
        out[i * slots + slot] = in_plane(scratch_.block_in.data(), kPlaneT + i, slot)[0];
        out[(3 + i) * slots + slot] = in_plane(scratch_.block_in.data(), kPlaneScale + i, slot)[0];
      }
      for (int i = 0; i < 9; ++i) out[(6 + i) * slots + slot] = rot_plane(i, slot)[0];
    }
  }

  void run() {
    TrackJob jobs[kBlockLanes];
    for (std::uint32_t l = 0; l < lane_count_; ++l) jobs[l] = lanes_[l].layer[0];
    tracks(jobs, scratch_.block_in.data(), cache_);
    rotations(scratch_.block_in.data(), scratch_.rot.data());
    std::uint32_t layers = 1;
    for (std::uint32_t l = 0; l < lane_count_; ++l) layers = std::max(layers, lanes_[l].layers);
    if (layers > 1) blend(layers);
    init_constants();
    init_root();
    const bool rows = write_.layout == WorldLayout::kRowMajor3x4;
    const bool streamed_rows = rows && write_.stream;
    // Skinning palettes (palette.hpp): the matrices are staged as 3×4 and a post-pass writes them.
    const bool palette = lanes_[0].rest_inverse != nullptr;
    const bool staged = streamed_rows || palette;
    float* world[kBlockLanes];
    for (std::uint32_t l = 0; l < kBlockLanes; ++l)
      world[l] = staged            ? scratch_.staging.data() + l * staged_floats(layout_.node_count)
                 : l < lane_count_ ? lanes_[l].world
                                   : scratch_.dummy_world.data();
    const ChainParams* chain_params[kBlockLanes];
    for (std::uint32_t l = 0; l < kBlockLanes; ++l)
      chain_params[l] = lanes_[l < lane_count_ ? l : 0].layer[0].clip->chains.data();
    SpecialArgs special;
    special.layout = &layout_;
    special.lanes = lane_count_;
    special.plane_slots = plane_slots_;
    special.in = scratch_.block_in.data();
    special.rot = scratch_.rot.data();
    special.state = scratch_.state.data();
    special.world = world;
    special.chain_params = chain_params;
    special.chain_scratch = scratch_.chain_scratch.data();
    special.kappa = layout_.needs_kappa;
    special.rows = rows || palette;
    for (const Level& lv : layout_.levels) {
      if (lv.batched_end > lv.batched_begin) {
        HierarchyArgs a;
        a.nodes = layout_.batched.data() + lv.batched_begin;
        a.count = lv.batched_end - lv.batched_begin;
        a.plane_slots = plane_slots_;
        a.constant_slot = layout_.padded_slots;
        a.in = scratch_.block_in.data();
        a.rot = scratch_.rot.data();
        a.state = scratch_.state.data();
        a.world = world;
        a.stream = write_.stream && !staged;
        a.rows = rows || palette;
        a.kappa = layout_.needs_kappa;
        kernels_.hierarchy(a);
      }
      for (std::uint32_t i = lv.special_begin; i < lv.special_end; ++i) {
        special.node = &layout_.special[i];
        kernels_.special(special);
      }
    }
    if (palette) write_palettes(lanes_, lane_count_, layout_.node_count, world, write_, kernels_);
    if (streamed_rows) {
      for (std::uint32_t l = 0; l < lane_count_; ++l) {
        if (write_.written == nullptr) {
          stream_copy(world[l], lanes_[l].world, static_cast<std::size_t>(layout_.node_count) * 12);
          continue;
        }
        // Level of detail: the runs of written nodes only (the others keep their matrices).
        for (std::uint32_t v = 0; v < layout_.node_count;) {
          if (write_.written[v] == 0) {
            ++v;
            continue;
          }
          std::uint32_t e = v;
          while (e < layout_.node_count && write_.written[e] != 0) ++e;
          stream_copy(world[l] + static_cast<std::size_t>(v) * 12,
                      lanes_[l].world + static_cast<std::size_t>(v) * 12,
                      static_cast<std::size_t>(e - v) * 12);
          v = e;
        }
      }
      stream_fence();
    }
  }

 private:
  // Layer blending (docs/blending.md): the layers' weights at every slot and lane, each further
  // layer's tracks and rotations evaluated from the records into layer_in and layer_rot, then
  // one kernel call over every slot that replaces layer 0's values (in block_in and rot) by the
  // blend where some layer counts. A lane with fewer layers evaluates its layer 0 again in their
  // place (the same cursors at the same times: nothing changes) with weight 0, as does every
  // layer of a lane that plays one clip only, so that its values stay its own.
  // Layer k's weights at every slot and lane into w, for the lanes that blend it (W) or add it
  // (A, `additive`): lane_weight · mask, 0 for the other lanes. True when no lane masks it: w is
  // then one row of lane weights that every slot shares.
  bool fill_weights(std::uint32_t k, bool additive, float* w) const {
    float lane_weight[kBlockLanes];
    const float* mask[kBlockLanes];
    bool masked = false;
    for (std::uint32_t l = 0; l < kBlockLanes; ++l) {
      const bool counts = l < lane_count_ && lanes_[l].layers > 1 && k < lanes_[l].layers &&
                          (lanes_[l].additive_ref[k] != nullptr) == additive;
      lane_weight[l] = counts ? lanes_[l].weight[k] : 0.0f;
      mask[l] = counts ? lanes_[l].slot_mask[k] : nullptr;
      masked = masked || mask[l] != nullptr;
    }
    if (!masked) {
      std::copy_n(lane_weight, kBlockLanes, w);
      return true;
    }
    for (std::uint32_t slot = 0; slot < layout_.slot_count; ++slot)
      for (std::uint32_t l = 0; l < kBlockLanes; ++l)
        w[slot * kBlockLanes + l] =
            mask[l] != nullptr ? lane_weight[l] * mask[l][slot] : lane_weight[l];
    return false;
  }

  // Layer k's additive references of every lane into kReferenceValues planes at `ref` (pitch
  // `plane`): a lane that does not add layer k gets t = 0, s = 1, R = I (weight 0 there anyway).
  void fill_references(std::uint32_t k, float* ref, std::size_t plane) const {
    static constexpr float kNeutral[kReferenceValues] = {0, 0, 0, 1, 1, 1, 1, 0,
                                                         0, 0, 1, 0, 0, 0, 1};
    const std::size_t slots = layout_.slot_count;
    const float* table[kBlockLanes];
    for (std::uint32_t l = 0; l < kBlockLanes; ++l)
      table[l] = l < lane_count_ && k < lanes_[l].layers ? lanes_[l].additive_ref[k] : nullptr;
    // Whole 16-lane rows, one after another: each line of the planes is written once.
    for (int v = 0; v < kReferenceValues; ++v) {
      const float* src[kBlockLanes];
      std::size_t step[kBlockLanes];  // 0: the neutral value at every slot
      for (std::uint32_t l = 0; l < kBlockLanes; ++l) {
        src[l] =
            table[l] != nullptr ? table[l] + static_cast<std::size_t>(v) * slots : &kNeutral[v];
        step[l] = table[l] != nullptr ? 1 : 0;
      }
      float* dst = ref + static_cast<std::size_t>(v) * plane;
      for (std::size_t slot = 0; slot < slots; ++slot, dst += kBlockLanes)
        for (std::uint32_t l = 0; l < kBlockLanes; ++l) dst[l] = src[l][slot * step[l]];
    }
  }

  void blend(std::uint32_t layers) {
    const std::size_t plane = static_cast<std::size_t>(layout_.padded_slots) * kBlockLanes;
    const std::size_t pitch = static_cast<std::size_t>(plane_slots_) * kBlockLanes;
    float* weights = scratch_.weights.data();
    kernels::BlendArgs a;
    for (std::uint32_t k = 0; k < layers; ++k) {
      a.weight_row[k] = fill_weights(k, false, weights + k * plane);
      // The one reference table every lane that adds layer k reads (a crowd's instances that
      // add the same clip from the same frame share it), or nullptr: none, or several.
      const float* shared = nullptr;
      bool adds = false, one_table = true;
      for (std::uint32_t l = 0; l < lane_count_; ++l) {
        const float* t = k < lanes_[l].layers ? lanes_[l].additive_ref[k] : nullptr;
        if (t == nullptr) continue;
        one_table = one_table && (!adds || t == shared);
        shared = t;
        adds = true;
      }
      if (!adds) continue;
      float* add_weight = weights + (kMaxLayers + k) * plane;
      a.add_weight_row[k] = fill_weights(k, true, add_weight);
      a.add_weight[k] = add_weight;
      // A shared table is read as it is, one value a slot for every lane (the other lanes'
      // weight is 0); several are copied into planes, a column each.
      a.ref_shared[k] = one_table;
      const float* ref = shared;
      std::size_t pitch_k = layout_.slot_count;
      if (!one_table) {
        float* planes = scratch_.references.data() + (k - 1) * kReferenceValues * plane;
        fill_references(k, planes, plane);
        ref = planes;
        pitch_k = plane;
      }
      for (int i = 0; i < 3; ++i) {
        a.ref_t[k][i] = ref + static_cast<std::size_t>(i) * pitch_k;
        a.ref_s[k][i] = ref + static_cast<std::size_t>(3 + i) * pitch_k;
      }
      for (int i = 0; i < 9; ++i) a.ref_r[k][i] = ref + static_cast<std::size_t>(6 + i) * pitch_k;
    }
    a.n = static_cast<std::size_t>(layout_.slot_count) * kBlockLanes;
    a.layers = layers;
    for (std::uint32_t k = 0; k < layers; ++k) {
      float* in = k == 0 ? scratch_.block_in.data()
                         : scratch_.layer_in.data() + (k - 1) * scratch_.block_in.size();
      float* rot =
          k == 0 ? scratch_.rot.data() : scratch_.layer_rot.data() + (k - 1) * scratch_.rot.size();
      if (k > 0) {
        TrackJob jobs[kBlockLanes];
        for (std::uint32_t l = 0; l < lane_count_; ++l)
          jobs[l] = lanes_[l].layer[k < lanes_[l].layers ? k : 0];
        tracks(jobs, in, nullptr);
        rotations(in, rot);
      }
      for (int i = 0; i < 3; ++i) {
        a.t[k][i] = in + static_cast<std::size_t>(kPlaneT + i) * pitch;
        a.s[k][i] = in + static_cast<std::size_t>(kPlaneScale + i) * pitch;
      }
      for (int i = 0; i < 9; ++i) a.r[k][i] = rot + static_cast<std::size_t>(i) * pitch;
      a.weight[k] = weights + k * plane;
    }
    for (int i = 0; i < 3; ++i) {
      a.out_t[i] = scratch_.block_in.data() + static_cast<std::size_t>(kPlaneT + i) * pitch;
      a.out_s[i] = scratch_.block_in.data() + static_cast<std::size_t>(kPlaneScale + i) * pitch;
    }
    for (int i = 0; i < 9; ++i) a.out_r[i] = rot_plane(i, 0);
    kernels_.blend(a);
  }

  // The tracks of every lane's clip `jobs[l]` into the input planes `block` (block_in's shape),
  // from the segment cache when there is one.
  void tracks(const TrackJob* jobs, float* block, float* cache) {
    std::array<std::uint32_t, kTrackClassCount> base{};
    for (int c = 1; c < kTrackClassCount; ++c) base[c] = base[c - 1] + layout_.track_count[c - 1];
    // Where each class's tracks start in the two parts of the cache.
    std::array<float*, kTrackClassCount> bounds{}, values{};
    if (cache != nullptr) {
      float* at = cache;
      for (int c = 0; c < kTrackClassCount; ++c) {
        bounds[c] = at;
        at += static_cast<std::size_t>(layout_.track_count[c]) * kBoundFields * kBlockLanes;
      }
      for (int c = 0; c < kTrackClassCount; ++c) {
        values[c] = at;
        at += static_cast<std::size_t>(layout_.track_count[c]) *
              static_cast<std::size_t>(value_fields(static_cast<TrackClass>(c))) * kBlockLanes;
      }
      for (std::uint32_t f = 0; f < layout_.file_count; ++f)
        for (std::uint32_t l = 0; l < kBlockLanes; ++l)
          scratch_.lane_times[f * kBlockLanes + l] =
              l < lane_count_ ? sample_time(jobs[l].file_times[f]) : 0.0f;
    }
    SectionLane lane[kBlockLanes];
    for (const Section& sec : layout_.sections) {
      const int ci = static_cast<int>(sec.cls);
      for (std::uint32_t l = 0; l < lane_count_; ++l) {
        const TrackJob& job = jobs[l];
        const TrackTable& table = job.clip->tracks[ci];
        lane[l].records = table.records.data();
        lane[l].start = table.start.data();
        lane[l].key_bounds = table.key_bounds.data();
        lane[l].quant =
            class_quantised(sec.cls)
                ? table.quant.data() + std::size_t{sec.track_begin} * 3 * class_components(sec.cls)
                : nullptr;
        lane[l].span = table.spans.data() + sec.track_begin;
        lane[l].cursor = job.cursors + base[ci] + sec.track_begin;
        lane[l].t = sample_time(job.file_times[sec.file]);
      }
      SectionArgs a;
      a.count = sec.count;
      a.lanes = lane_count_;
      a.lane = lane;
      a.block = block + static_cast<std::size_t>(sec.slot_begin) * kBlockLanes;
      a.plane_stride = static_cast<std::size_t>(plane_slots_) * kBlockLanes;
      a.plane = sec.plane;
      if (cache != nullptr) {
        a.bounds =
            bounds[ci] + static_cast<std::size_t>(sec.track_begin) * kBoundFields * kBlockLanes;
        a.values = values[ci] + static_cast<std::size_t>(sec.track_begin) *
                                    static_cast<std::size_t>(value_fields(sec.cls)) * kBlockLanes;
        a.times = scratch_.lane_times.data() + static_cast<std::size_t>(sec.file) * kBlockLanes;
        kernels_.cached_section[ci](a);
      } else {
        kernels_.section[ci](a);
      }
    }
  }

  const float* in_plane(const float* block, int q, std::uint32_t slot) const {
    return block + (static_cast<std::size_t>(q) * plane_slots_ + slot) * kBlockLanes;
  }
  float* rot_plane(int r, std::uint32_t slot) {
    return scratch_.rot.data() + (static_cast<std::size_t>(r) * plane_slots_ + slot) * kBlockLanes;
  }

  // The rotation runs of the input planes `block` into the rotation planes `rot`.
  void rotations(const float* block, float* rot) {
    for (const RotationRun& run : layout_.rotations) {
      const std::size_t n = static_cast<std::size_t>(run.count) * kBlockLanes;
      float* r[9];
      for (int i = 0; i < 9; ++i)
        r[i] = rot + (static_cast<std::size_t>(i) * plane_slots_ + run.slot_begin) * kBlockLanes;
      const auto euler_in = [&](int i) { return in_plane(block, kPlaneEuler + i, run.slot_begin); };
      const auto aux_in = [&](int i) { return in_plane(block, kPlaneAux + i, run.slot_begin); };
      switch (run.kind) {
        case RotationKind::kEuler: {
          kernels::EulerArgs a;
          a.n = n;
          a.order = static_cast<kernels::EulerOrder>(run.euler_order);
          for (int i = 0; i < 3; ++i) a.angle[i] = euler_in(i);
          std::copy(r, r + 9, a.r);
          kernels_.euler(a);
          break;
        }
        case RotationKind::kAxis: {
          kernels::RotateAxisArgs a;
          a.n = n;
          for (int i = 0; i < 3; ++i) a.axis[i] = aux_in(i);
          a.angle = aux_in(3);
          for (int i = 0; i < 3; ++i) a.fallback_axis[i] = aux_in(4 + i);
          std::copy(r, r + 9, a.r);
          kernels_.rotate_axis(a);
          break;
        }
        case RotationKind::kOxy: {
          kernels::OrthonormalizeArgs a;
          a.n = n;
          for (int i = 0; i < 3; ++i) a.x[i] = aux_in(i);
          for (int i = 0; i < 3; ++i) a.y[i] = aux_in(3 + i);
          std::copy(r, r + 9, a.r);
          kernels_.orthonormalize_xy(a);
          break;
        }
        case RotationKind::kNone:
          break;
      }
    }
  }

  float* state_of(std::uint32_t slot) {
    return scratch_.state.data() + static_cast<std::size_t>(slot) * kStateFloats * kBlockLanes;
  }

  // The constant slot (the last of each plane, never written by tracks or rotation runs):
  // translation 0, scale 1, R = I, for the inputs a batched node does not have.
  void init_constants() {
    const std::uint32_t c = layout_.padded_slots;
    for (int q = 0; q < 3; ++q) {
      std::fill_n(scratch_.block_in.data() +
                      (static_cast<std::size_t>(kPlaneT + q) * plane_slots_ + c) * kBlockLanes,
                  kBlockLanes, 0.0f);
      std::fill_n(scratch_.block_in.data() +
                      (static_cast<std::size_t>(kPlaneScale + q) * plane_slots_ + c) * kBlockLanes,
                  kBlockLanes, 1.0f);
    }
    for (int r = 0; r < kRotationPlanes; ++r)
      std::fill_n(rot_plane(r, c), kBlockLanes, r % 4 == 0 ? 1.0f : 0.0f);
  }

  void init_root() {
    float* root = state_of(layout_.root_slot());
    static constexpr float kIdentity[kStateFloats] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0,
                                                      0, 0, 1, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1};
    for (int k = 0; k < kStateFloats; ++k)
      std::fill_n(root + static_cast<std::size_t>(k) * kBlockLanes, kBlockLanes, kIdentity[k]);
  }

  const Layout& layout_;
  const LaneJob* lanes_;
  std::uint32_t lane_count_;
  ScratchData& scratch_;
  const simd::Implementation& kernels_;
  std::uint32_t plane_slots_;  // slots from one block plane to the next (plane_slots())
  WorldWrite write_;
  float* cache_;  // the block's segment cache, or nullptr
};

}  // namespace

kernels::FloatBuffer additive_reference(const ClipData& clip, const double* file_times,
                                        const simd::Implementation& kernels) {
  const Layout& layout = *clip.layout;
  kernels::FloatBuffer out(static_cast<std::size_t>(kReferenceValues) * layout.slot_count, 0.0f);
  if (layout.slot_count == 0) return out;
  ScratchData scratch;
  scratch.ensure(layout);
  std::vector<std::int32_t> cursors(layout.total_tracks());
  reset_cursors(clip, cursors.data());
  LaneJob job;
  job.layer[0] = {&clip, cursors.data(), file_times};
  Block(layout, &job, 1, scratch, kernels, {}, nullptr).locals(out.data());
  return out;
}

void evaluate_block(const Layout& layout, const LaneJob* lanes, std::uint32_t n,
                    ScratchData& scratch, const simd::Implementation& kernels, WorldWrite write,
                    float* cache) {
  bool blending = false;
  for (std::uint32_t l = 0; l < n; ++l) blending = blending || lanes[l].layers > 1;
  scratch.ensure(layout, blending);
  Block(layout, lanes, n, scratch, kernels, write, cache).run();
}

}  // namespace niff2::crowd
