// Block evaluation (playback.hpp): tracks per lane, transpose into the block, rotation kernels,
// then the schedule level by level: one batched SIMD hierarchy pass per level, and the special
// nodes (constraints, billboards, IK, root/parent frames) per lane in double precision, exactly
// as engine/reference/evaluate.cpp does them. Baseline TU.
#include "crowd/playback.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

namespace niff2::engine {

using reference::AimSpec;
using reference::Axis;
using reference::hadamard;
using reference::Mat3;
using reference::Vec3;
using reference::operator+;
using reference::operator*;

// ---- scratch ------------------------------------------------------------------------------------

bool ScratchData::fits(const Layout& layout) const {
  return layout.padded_slots <= padded_slots && layout.node_count <= nodes &&
         layout.chains.size() <= chains && layout.file_count <= files;
}

void ScratchData::ensure(const Layout& layout) {
  if (fits(layout)) return;
  padded_slots = std::max(padded_slots, layout.padded_slots);
  nodes = std::max(nodes, layout.node_count);
  chains = std::max(chains, static_cast<std::uint32_t>(layout.chains.size()));
  files = std::max(files, layout.file_count);
  const std::size_t sp = padded_slots;
  lane_in.assign(kBlockLanes * kInputPlanes * sp + kBlockLanes, 0.0f);  // + vector overrun
  block_in.assign(kInputPlanes * sp * kBlockLanes, 0.0f);
  rot.assign(kRotationPlanes * sp * kBlockLanes, 0.0f);
  state.assign((sp + 1) * kStateFloats * kBlockLanes, 0.0f);
  dummy_world.assign(static_cast<std::size_t>(nodes) * 16, 0.0f);
  chains_buf.assign(static_cast<std::size_t>(chains) * kBlockLanes, LaneChain{});
  file_times.assign(static_cast<std::size_t>(files) * kBlockLanes, 0.0);
}

std::size_t ScratchData::bytes() const {
  return (lane_in.size() + block_in.size() + rot.size() + state.size() + dummy_world.size()) *
             sizeof(float) +
         chains_buf.size() * sizeof(LaneChain) + file_times.size() * sizeof(double);
}

// ---- helpers ------------------------------------------------------------------------------------

Kernels select_kernels(const std::string& isa) {
  kernels::Isa chosen = kernels::active_isa();
  if (!isa.empty()) {
    const auto parsed = kernels::parse_isa_name(isa);
    if (!parsed) throw std::invalid_argument("unknown ISA '" + isa + "'");
    chosen = *parsed;
  }
  Kernels k;
  k.crowd = crowd_kernels_for(chosen);
  k.math = kernels::kernels_for(chosen);
  if (k.crowd == nullptr || k.math == nullptr)
    throw std::invalid_argument("this CPU cannot run ISA '" +
                                std::string(kernels::isa_name(chosen)) + "'");
  return k;
}

void reset_cursors(const ClipData& clip, std::int32_t* cursors) {
  std::size_t at = 0;
  for (const TrackTable& t : clip.tracks)
    for (std::int32_t f : t.first) cursors[at++] = f;
}

float sample_time(double t) {
  if (!(t > -1e30)) return -1e30f;  // NaN too: like t <= k_0 (reference segment_index)
  if (t > 1e30) return 1e30f;
  float f = static_cast<float>(t);
  if (static_cast<double>(f) > t) f = std::nextafter(f, -INFINITY);
  return f;
}

namespace {

// §3 node state in double, as evaluate.cpp keeps it.
struct State {
  Vec3 p{0, 0, 0};
  Mat3 L;
  Mat3 Q;
  Vec3 sigma{1, 1, 1};
  Vec3 kappa{1, 1, 1};
};

Vec3 transform_point(const State& s, const Vec3& x) {
  return s.L * hadamard(s.sigma, x) + s.p;
}

class Block {
 public:
  Block(const Layout& layout, const LaneJob* lanes, std::uint32_t n, ScratchData& s,
        const Kernels& k, bool stream)
      : layout_(layout),
        lanes_(lanes),
        n_(n),
        s_(s),
        k_(k),
        sp_(layout.padded_slots),
        stream_(stream) {}

  void run() {
    tracks();
    transpose();
    rotations();
    init_root();
    float* world[kBlockLanes];
    for (std::uint32_t l = 0; l < kBlockLanes; ++l)
      world[l] = l < n_ ? lanes_[l].world : s_.dummy_world.data();
    for (const Level& lv : layout_.levels) {
      if (lv.batched_end > lv.batched_begin) {
        HierarchyArgs a;
        a.nodes = layout_.batched.data() + lv.batched_begin;
        a.count = lv.batched_end - lv.batched_begin;
        a.padded_slots = sp_;
        a.in = s_.block_in.data();
        a.rot = s_.rot.data();
        a.state = s_.state.data();
        a.world = world;
        a.stream = stream_;
        k_.crowd->hierarchy(a);
      }
      for (std::uint32_t i = lv.special_begin; i < lv.special_end; ++i) {
        const SpecialNode& sn = layout_.special[i];
        for (std::uint32_t l = 0; l < n_; ++l) special(sn, l);
      }
    }
  }

 private:
  float* lane_in(std::uint32_t l) {
    return s_.lane_in.data() + static_cast<std::size_t>(l) * kInputPlanes * sp_;
  }

  void tracks() {
    std::array<std::uint32_t, kTrackClassCount> base{};
    for (int c = 1; c < kTrackClassCount; ++c) base[c] = base[c - 1] + layout_.track_count[c - 1];
    const std::uint32_t tracks = layout_.total_tracks();
    for (std::uint32_t l = 0; l < n_; ++l) {
      if (l + 2 < n_) prefetch_lines(lanes_[l + 2].cursors, tracks * sizeof(std::int32_t));
      if (l + 1 < n_) prefetch(lanes_[l + 1], base);
      const LaneJob& job = lanes_[l];
      float* in = lane_in(l);
      for (const Section& sec : layout_.sections) {
        const int ci = static_cast<int>(sec.cls);
        const TrackTable& table = job.clip->tracks[ci];
        SectionArgs a;
        a.count = sec.count;
        a.t = sample_time(job.file_times[sec.file]);
        a.records = table.records.data();
        a.first = table.first.data() + sec.track_begin;
        a.last = table.last.data() + sec.track_begin;
        a.cursor = job.cursors + base[ci] + sec.track_begin;
        a.rows = in + static_cast<std::size_t>(sec.slot_begin) * kInputPlanes;
        a.plane = sec.plane;
        k_.crowd->section[ci](a);
      }
    }
  }

  static void prefetch_lines(const void* p, std::size_t bytes) {
    const char* c = static_cast<const char*>(p);
    for (std::size_t b = 0; b < bytes; b += 64) __builtin_prefetch(c + b);
  }

  // The records the next lane's cursors point at (its cursors were prefetched a lane earlier):
  // fetching them while this lane computes hides most of the miss latency.
  void prefetch(const LaneJob& job, const std::array<std::uint32_t, kTrackClassCount>& base) const {
    for (int ci = 0; ci < kTrackClassCount; ++ci) {
      const std::uint32_t count = layout_.track_count[ci];
      if (count == 0) continue;
      const float* rec = job.clip->tracks[ci].records.data();
      const std::int32_t* cur = job.cursors + base[ci];
      const int bytes = class_stride(static_cast<TrackClass>(ci)) * 4;
      for (std::uint32_t j = 0; j < count; ++j) {
        const char* p = reinterpret_cast<const char*>(rec + cur[j]);
        for (int b = 0; b < bytes; b += 64) __builtin_prefetch(p + b);
      }
    }
  }

  void transpose() {
    const float* lanes[kBlockLanes];
    for (std::uint32_t l = 0; l < kBlockLanes; ++l) lanes[l] = lane_in(l < n_ ? l : 0);
    TransposeArgs a;
    a.lanes = lanes;
    a.block = s_.block_in.data();
    a.padded_slots = sp_;
    k_.crowd->transpose(a);
  }

  const float* in_plane(int q, std::uint32_t slot) const {
    return s_.block_in.data() + (static_cast<std::size_t>(q) * sp_ + slot) * kBlockLanes;
  }
  float* rot_plane(int r, std::uint32_t slot) {
    return s_.rot.data() + (static_cast<std::size_t>(r) * sp_ + slot) * kBlockLanes;
  }

  void rotations() {
    for (const RotationRun& run : layout_.rotations) {
      const std::size_t n = static_cast<std::size_t>(run.count) * kBlockLanes;
      float* r[9];
      for (int i = 0; i < 9; ++i) r[i] = rot_plane(i, run.slot_begin);
      const auto euler_in = [&](int i) { return in_plane(kPlaneEuler + i, run.slot_begin); };
      const auto aux_in = [&](int i) { return in_plane(kPlaneAux + i, run.slot_begin); };
      switch (run.kind) {
        case RotationKind::kEuler: {
          kernels::EulerArgs a;
          a.n = n;
          a.order = static_cast<kernels::EulerOrder>(run.euler_order);
          for (int i = 0; i < 3; ++i) a.angle[i] = euler_in(i);
          std::copy(r, r + 9, a.r);
          k_.math->euler(a);
          break;
        }
        case RotationKind::kAxis: {
          kernels::RotateAxisArgs a;
          a.n = n;
          for (int i = 0; i < 3; ++i) a.axis[i] = aux_in(i);
          a.angle = aux_in(3);
          for (int i = 0; i < 3; ++i) a.fallback_axis[i] = aux_in(4 + i);
          std::copy(r, r + 9, a.r);
          k_.math->rotate_axis(a);
          break;
        }
        case RotationKind::kOxy: {
          kernels::OrthonormalizeArgs a;
          a.n = n;
          for (int i = 0; i < 3; ++i) a.x[i] = aux_in(i);
          for (int i = 0; i < 3; ++i) a.y[i] = aux_in(3 + i);
          std::copy(r, r + 9, a.r);
          k_.math->orthonormalize_xy(a);
          break;
        }
        case RotationKind::kNone:
          break;
      }
    }
  }

  float* state_of(std::uint32_t slot) {
    return s_.state.data() + static_cast<std::size_t>(slot) * kStateFloats * kBlockLanes;
  }

  void init_root() {
    float* root = state_of(layout_.root_slot());
    static constexpr float kIdentity[kStateFloats] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0,
                                                      0, 0, 1, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1};
    for (int k = 0; k < kStateFloats; ++k)
      std::fill_n(root + static_cast<std::size_t>(k) * kBlockLanes, kBlockLanes, kIdentity[k]);
  }

  // ---- per-lane double-precision steps (evaluate.cpp) ----

  State read(std::uint32_t slot, std::uint32_t l) {
    const float* s = state_of(slot) + l;
    auto at = [&](int k) {
      return static_cast<double>(s[static_cast<std::size_t>(k) * kBlockLanes]);
    };
    State st;
    for (int i = 0; i < 3; ++i) st.p[static_cast<std::size_t>(i)] = at(kStateP + i);
    for (int i = 0; i < 9; ++i) st.Q.m[static_cast<std::size_t>(i)] = at(kStateQ + i);
    for (int i = 0; i < 9; ++i) st.L.m[static_cast<std::size_t>(i)] = at(kStateL + i);
    for (int i = 0; i < 3; ++i) st.sigma[static_cast<std::size_t>(i)] = at(kStateSigma + i);
    for (int i = 0; i < 3; ++i) st.kappa[static_cast<std::size_t>(i)] = at(kStateKappa + i);
    return st;
  }

  Vec3 read_p(std::int32_t slot, std::uint32_t l) {
    const float* s = state_of(static_cast<std::uint32_t>(slot)) + l;
    return {s[0], s[kBlockLanes], s[2 * kBlockLanes]};
  }

  void write(std::uint32_t slot, std::uint32_t node, std::uint32_t l, const State& st) {
    float* s = state_of(slot) + l;
    auto put = [&](int k, double v) {
      s[static_cast<std::size_t>(k) * kBlockLanes] = static_cast<float>(v);
    };
    for (int i = 0; i < 3; ++i) put(kStateP + i, st.p[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 9; ++i) put(kStateQ + i, st.Q.m[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 9; ++i) put(kStateL + i, st.L.m[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 3; ++i) put(kStateSigma + i, st.sigma[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 3; ++i) put(kStateKappa + i, st.kappa[static_cast<std::size_t>(i)]);
    float* w = lanes_[l].world + static_cast<std::size_t>(node) * 16;
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r)
        w[c * 4 + r] = static_cast<float>(st.L(r, c) * st.sigma[static_cast<std::size_t>(c)]);
      w[c * 4 + 3] = 0.0f;
    }
    for (int r = 0; r < 3; ++r) w[12 + r] = static_cast<float>(st.p[static_cast<std::size_t>(r)]);
    w[15] = 1.0f;
  }

  Vec3 input3(std::uint8_t flags, std::uint8_t flag, int plane, std::uint32_t slot, std::uint32_t l,
              double fallback) const {
    if ((flags & flag) == 0) return {fallback, fallback, fallback};
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[static_cast<std::size_t>(i)] = in_plane(plane + i, slot)[l];
    return v;
  }

  Mat3 local_rotation(std::uint8_t flags, std::uint32_t slot, std::uint32_t l) {
    Mat3 r;
    if ((flags & kHasR) == 0) return r;
    for (int i = 0; i < 9; ++i)  // + 0: one sign of zero on every ISA (see bodies::hierarchy)
      r.m[static_cast<std::size_t>(i)] = rot_plane(i, slot)[l] + 0.0f;
    return r;
  }

  void special(const SpecialNode& sn, std::uint32_t l) {
    switch (sn.kind) {
      case SpecialKind::kOrdinary:
        return write(sn.slot, sn.node, l, ordinary(sn, l));
      case SpecialKind::kJoint0:
        return write(sn.slot, sn.node, l, joint0(sn, l));
      case SpecialKind::kJoint1:
        return write(sn.slot, sn.node, l, joint1(sn, l));
      case SpecialKind::kEffector:
        return write(sn.slot, sn.node, l, effector(sn, l));
      case SpecialKind::kParentFrame:
        return write(sn.slot, sn.node, l, read(sn.parent_slot, l));
      case SpecialKind::kRootFrame:
        return write(sn.slot, sn.node, l, State{});
    }
  }

  std::int32_t target(const SpecialNode& sn, Constraint c) const {
    return sn.target[static_cast<std::size_t>(c)];
  }

  // evaluate.cpp ordinary(): §3 with the §4 constraints (position, rotation, scale) and §8.6.
  State ordinary(const SpecialNode& sn, std::uint32_t l) {
    const State parent = read(sn.parent_slot, l);
    const Vec3 t = input3(sn.flags, kHasT, kPlaneT, sn.slot, l, 0);
    const Mat3 r_loc = local_rotation(sn.flags, sn.slot, l);
    const Vec3 u = input3(sn.flags, kHasU, kPlaneScale, sn.slot, l, 1);
    const Vec3 c = input3(sn.flags, kHasC, kPlaneScale, sn.slot, l, 1);
    State s;
    s.p = transform_point(parent, t);
    if (const std::int32_t pos = target(sn, Constraint::kPosition); pos != kNoSlot)
      s.p = read_p(pos, l);

    std::optional<Mat3> r_cns;
    if (const std::int32_t orient = target(sn, Constraint::kOrientation); orient != kNoSlot) {
      r_cns = read(static_cast<std::uint32_t>(orient), l).Q;
    } else {
      const std::pair<Constraint, Axis> kAims[3] = {{Constraint::kDirection, Axis::kX},
                                                    {Constraint::kUpVector, Axis::kY},
                                                    {Constraint::kPreferredAxis, Axis::kZ}};
      AimSpec spec;
      int aims = 0;
      for (const auto& [con, axis] : kAims) {
        const std::int32_t tg = target(sn, con);
        if (tg == kNoSlot) continue;
        if (aims == 0) {
          spec.primary = axis;
          spec.primary_target = read_p(tg, l);
        } else if (aims == 1) {  // a third one is ignored (rotation-constraint-conflict)
          spec.secondary = axis;
          spec.secondary_target = read_p(tg, l);
        }
        ++aims;
      }
      if (aims > 0) {
        r_cns = reference::aim_frame(spec, s.p, parent.Q);
      } else if (sn.billboard) {  // §8.6: row Z | Y, or Z | none without the upper Obj
        AimSpec bb;
        bb.primary = Axis::kZ;
        bb.primary_target_valid = sn.lookat_slot != kNoSlot;
        if (bb.primary_target_valid) bb.primary_target = read_p(sn.lookat_slot, l);
        if (sn.upper_slot != kNoSlot) {
          bb.secondary = Axis::kY;
          bb.secondary_target = read_p(sn.upper_slot, l);
        }
        r_cns = reference::aim_frame(bb, s.p, parent.Q);
      }
    }
    Mat3 base;
    if (r_cns) {
      s.Q = *r_cns * r_loc;
      base = s.Q;
    } else {
      s.Q = parent.Q * r_loc;
      base = parent.L * r_loc;
    }
    s.L = base * Mat3::diagonal(c);
    s.sigma = hadamard(parent.sigma, u);
    s.kappa = hadamard(parent.kappa, c);
    if (const std::int32_t us = target(sn, Constraint::kUniqueScale); us != kNoSlot)
      s.sigma = read(static_cast<std::uint32_t>(us), l).sigma;
    if (const std::int32_t cs = target(sn, Constraint::kClassicalScale); cs != kNoSlot) {
      const State tg = read(static_cast<std::uint32_t>(cs), l);
      Vec3 cc{};
      for (std::size_t i = 0; i < 3; ++i)
        cc[i] = parent.kappa[i] == 0 ? 0 : tg.kappa[i] / parent.kappa[i];
      s.L = base * Mat3::diagonal(cc);
      s.kappa = tg.kappa;
    }
    return s;
  }

  LaneChain& chain(std::uint32_t c, std::uint32_t l) {
    return s_.chains_buf[static_cast<std::size_t>(c) * kBlockLanes + l];
  }

  Vec3 joint_scale(bool scaled, std::int32_t slot, std::uint32_t l) const {
    if (!scaled) return {1, 1, 1};
    return input3(kHasU, kHasU, kPlaneScale, static_cast<std::uint32_t>(slot), l, 1);
  }

  // §6, evaluate.cpp joint0(): the whole chain is solved here.
  State joint0(const SpecialNode& sn, std::uint32_t l) {
    const ChainLayout& cl = layout_.chains[sn.chain];
    const ChainParams& cp = lanes_[l].clip->chains[sn.chain];
    LaneChain& sol = chain(sn.chain, l);
    const State root = read(cl.root_slot, l);
    sol.root_sigma = root.sigma;
    sol.root_kappa = root.kappa;

    reference::IkInput in;
    in.root_position = root.p;
    in.root_rotation = root.Q;
    sol.s0 = joint_scale(cl.joint0_scaled, cl.joint0_slot, l);
    in.length0 = std::max(0.0, static_cast<double>(cp.length0) * sol.s0[0]);
    if (cl.joint1_slot != kNoSlot) {
      sol.s1 = joint_scale(cl.joint1_scaled, cl.joint1_slot, l);
      in.length1 = std::max(0.0, static_cast<double>(cp.length1) * sol.s1[0]);
    } else {
      sol.s1 = {1, 1, 1};
      in.length1 = 0;
    }
    if (cl.goal_slot != kNoSlot) {
      in.goal = read_p(cl.goal_slot, l);
    } else {  // the effector's own translation as a world position
      in.goal = input3(cl.effector_flags, kHasT, kPlaneT,
                       static_cast<std::uint32_t>(cl.effector_slot), l, 0);
    }
    switch (cl.plane) {
      case PlaneSource::kUpVector:
        in.plane = reference::PlaneSource::kUpVector;
        in.plane_target = read_p(cl.plane_slot, l);
        break;
      case PlaneSource::kPreferredAxis:
        in.plane = reference::PlaneSource::kPreferredAxis;
        in.plane_target = read_p(cl.plane_slot, l);
        break;
      case PlaneSource::kRootZ:
        break;
    }
    in.resplane_axis = {cp.resplane[0], cp.resplane[1], cp.resplane[2]};
    in.bend_down = cp.bend_down;
    sol.ik = reference::solve_two_bone(in);

    State s;
    s.p = sol.ik.joint0_position;
    s.Q = s.L = sol.ik.joint0_rotation;
    s.sigma = hadamard(root.sigma, sol.s0);
    s.kappa = root.kappa;
    return s;
  }

  State joint1(const SpecialNode& sn, std::uint32_t l) {
    const LaneChain& sol = chain(sn.chain, l);
    State s;
    s.p = sol.ik.joint1_position;
    s.Q = s.L = sol.ik.joint1_rotation;
    s.sigma = hadamard(hadamard(sol.root_sigma, sol.s0), sol.s1);
    s.kappa = sol.root_kappa;
    return s;
  }

  State effector(const SpecialNode& sn, std::uint32_t l) {
    const LaneChain& sol = chain(sn.chain, l);
    const Mat3 r_e = local_rotation(sn.flags, sn.slot, l);
    State s;
    s.p = sol.ik.tip;
    s.Q = s.L = sol.ik.joint1_rotation * r_e;
    s.sigma = hadamard(hadamard(sol.root_sigma, sol.s0), sol.s1);
    s.kappa = sol.root_kappa;
    return s;
  }

  const Layout& layout_;
  const LaneJob* lanes_;
  std::uint32_t n_;
  ScratchData& s_;
  const Kernels& k_;
  std::uint32_t sp_;
  bool stream_;
};

}  // namespace

void evaluate_block(const Layout& layout, const LaneJob* lanes, std::uint32_t n,
                    ScratchData& scratch, const Kernels& k, bool stream) {
  scratch.ensure(layout);
  Block(layout, lanes, n, scratch, k, stream).run();
}

}  // namespace niff2::engine
