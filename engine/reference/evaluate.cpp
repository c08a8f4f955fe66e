// The reference evaluator: walks the Scene's schedule (§5) and applies §3 (hierarchy), §4
// (constraints), §8.6 (billboards) and §6 (IK) per node with the rules of rules.hpp.
// §7: clip ranges and looping.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <variant>

#include "niff2/reference.hpp"
#include "reference/reference_doubles.hpp"
#include "reference/rules.hpp"

namespace niff2 {

// ---- §7 clips ---------------------------------------------------------------------------------

ClipRange clip_range(const File& file) {
  bool any = false;
  double lo = 0, hi = 0;
  auto add = [&](double k) {
    if (!any || k < lo) lo = k;
    if (!any || k > hi) hi = k;
    any = true;
  };
  auto add_keys = [&](const auto& keys) {
    for (const auto& k : keys) add(static_cast<double>(k.key));
  };
  if (const AnimList* anims = file.anims()) {
    for (const AnimGroup& g : anims->elements) {
      if (g.channels) {
        const ChannelBlock& cb = *g.channels;
        add_keys(cb.rotate_axis);
        add_keys(cb.rotate_x);
        add_keys(cb.rotate_y);
        add_keys(cb.rotate_z);
        add_keys(cb.orientation_xy);
        add_keys(cb.translation);
        add_keys(cb.unique_scale);
        add_keys(cb.classical_scale);
      }
      for (const AnimRecord& r : g.records)
        if (const auto* key = std::get_if<AnimKeyBody>(&r.body)) add(static_cast<double>(key->key));
      if (g.anim_type == static_cast<u32>(AnimType::kFull) && !g.records.empty()) {
        add(0);
        add(static_cast<double>(g.records.size() - 1));
      }
    }
  }
  return any ? ClipRange{lo, hi} : ClipRange{0, 0};
}

double wrap_time(double t, ClipRange range) {
  if (!(range.end > range.start)) return t;
  const double length = range.end - range.start;
  double m = std::fmod(t - range.start, length);
  if (m < 0) m += length;
  if (m >= length) m = 0;  // a tiny negative remainder rounded up to the period
  return range.start + m;
}

namespace reference {

namespace {

// §3: what each node keeps.
struct State {
  Vec3 p{0, 0, 0};
  Mat3 L;
  Mat3 Q;
  Vec3 sigma{1, 1, 1};
  Vec3 kappa{1, 1, 1};
};

NodePose to_pose(const State& s) {
  NodePose out;
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) {
      const std::size_t c = static_cast<std::size_t>(col), r = static_cast<std::size_t>(row);
      out.world[c * 4 + r] = s.L(row, col) * s.sigma[c];
      out.rotation[c * 3 + r] = s.Q(row, col);
      out.linear[c * 3 + r] = s.L(row, col);
    }
    out.world[static_cast<std::size_t>(col) * 4 + 3] = 0;
  }
  for (std::size_t r = 0; r < 3; ++r) {
    out.world[12 + r] = s.p[r];
    out.position[r] = s.p[r];
    out.unique_scale[r] = s.sigma[r];
    out.classical_scale[r] = s.kappa[r];
  }
  out.world[15] = 1;
  return out;
}

Vec3 vec3(const Vec3f& v) {
  return {static_cast<double>(static_cast<float>(v[0])),
          static_cast<double>(static_cast<float>(v[1])),
          static_cast<double>(static_cast<float>(v[2]))};
}

using reference::from_bodies;
using reference::to_bodies;

detail::NodeState<ReferenceDoubles> to_bodies(const State& s) {
  return {to_bodies(s.p), to_bodies(s.Q), to_bodies(s.L), to_bodies(s.sigma), to_bodies(s.kappa)};
}
State from_bodies(const detail::NodeState<ReferenceDoubles>& s) {
  State out;
  out.p = from_bodies(s.p);
  out.Q = from_bodies(s.Q);
  out.L = from_bodies(s.L);
  out.sigma = from_bodies(s.sigma);
  out.kappa = from_bodies(s.kappa);
  return out;
}

struct ChainSolution {
  IkSolution ik;
  Vec3 s0{1, 1, 1}, s1{1, 1, 1};
  State root;  // the ChainRoot's state
};

class Evaluator {
 public:
  // Layer 0's scene gives the structure (hierarchy, constraints, IK); every layer its local
  // values (docs/blending.md).
  explicit Evaluator(std::span<const BlendLayer> layers)
      : scene_(*layers.front().scene),
        frames_(layers.front().file_frames),
        layers_(layers),
        states_(scene_.nodes().size()),
        solutions_(scene_.chains().size()) {}

  std::vector<NodePose> run() {
    for (NodeId v : scene_.order()) {
      const SceneNode& n = scene_.node(v);
      switch (n.ik) {
        case IkMode::kOrdinary:
          states_[v] = ordinary(n);
          break;
        case IkMode::kJoint0:
          states_[v] = joint0(n);
          break;
        case IkMode::kJoint1:
          states_[v] = joint1(n);
          break;
        case IkMode::kEffector:
          states_[v] = effector(n);
          break;
        case IkMode::kParentFrame:
          states_[v] = parent_state(n);
          break;  // §8.21
        case IkMode::kRootFrame:
          states_[v] = State{};
          break;  // §8.21
      }
    }
    std::vector<NodePose> out;
    out.reserve(states_.size());
    for (const State& s : states_) out.push_back(to_pose(s));
    return out;
  }

 private:
  double frame_of(const SceneNode& n) const { return frames_[n.ref.file]; }

  // The node's local values (§2): its own channels with one layer, else the blend of every
  // layer's at the node (docs/blending.md).
  LocalTransform local_of(const SceneNode& n) const {
    if (layers_.size() <= 1) return sample_local(n.group, frame_of(n));
    const auto v = static_cast<NodeId>(&n - scene_.nodes().data());
    std::vector<LocalTransform> locals, references;
    std::vector<WeightedLocal> weighted;
    locals.reserve(layers_.size());
    references.reserve(layers_.size());
    for (const BlendLayer& layer : layers_) {
      const SceneNode& nk = layer.scene->node(v);
      locals.push_back(sample_local(nk.group, layer.file_frames[nk.ref.file]));
      references.push_back(layer.reference_frames.empty()
                               ? LocalTransform{}
                               : sample_local(nk.group, layer.reference_frames[nk.ref.file]));
    }
    for (std::size_t k = 0; k < layers_.size(); ++k) {
      const BlendLayer& layer = layers_[k];
      const double m = layer.mask.empty() ? 1.0 : static_cast<double>(layer.mask[v]);
      weighted.push_back({&locals[k], layer.weight * m,
                          layer.reference_frames.empty() ? nullptr : &references[k]});
    }
    return blend_locals(weighted);
  }

  const State& parent_state(const SceneNode& n) const {
    static const State kSceneRoot{};
    return n.parent == kNoNode ? kSceneRoot : states_[n.parent];
  }

  const State* active_target(const SceneNode& n, Constraint c) const {
    const ConstraintSlot& slot = n.constraints[static_cast<std::size_t>(c)];
    return slot.active() ? &states_[slot.target] : nullptr;
  }

  // §3 composition with the §4 constraints and the §8.6 billboard frame: the node's inputs and
  // its active targets, composed by the rule body the engine shares (rule_bodies.hpp).
  State ordinary(const SceneNode& n) const {
    LocalTransform local = local_of(n);
    if (n.billboard.enabled) {  // §2.1: t = 0, scale 1, the rotation is an aim frame
      local.t = {0, 0, 0};
      local.R = Mat3::identity();
      local.u = {1, 1, 1};
      local.c = {1, 1, 1};
    }
    detail::LocalInputs<ReferenceDoubles> inputs;
    inputs.t = to_bodies(local.t);
    inputs.R = to_bodies(local.R);
    inputs.u = to_bodies(local.u);
    inputs.c = to_bodies(local.c);

    detail::ConstraintTargets<ReferenceDoubles> targets;
    if (const State* target = active_target(n, Constraint::kPosition)) {
      targets.has_position = true;
      targets.position = to_bodies(target->p);
    }
    if (const State* target = active_target(n, Constraint::kOrientation)) {
      targets.has_orientation = true;
      targets.orientation = to_bodies(target->Q);
    }
    const Constraint kAims[3] = {Constraint::kDirection, Constraint::kUpVector,
                                 Constraint::kPreferredAxis};
    for (std::size_t axis = 0; axis < 3; ++axis) {
      if (const State* target = active_target(n, kAims[axis])) {
        targets.has_aim[axis] = true;
        targets.aim_target[axis] = to_bodies(target->p);
      }
    }
    targets.billboard = n.billboard.enabled;
    if (n.billboard.lookat != kNoNode) {
      targets.has_lookat = true;
      targets.lookat = to_bodies(states_[n.billboard.lookat].p);
    }
    if (n.billboard.upper != kNoNode) {
      targets.has_upper = true;
      targets.upper = to_bodies(states_[n.billboard.upper].p);
    }
    if (const State* target = active_target(n, Constraint::kUniqueScale)) {
      targets.has_unique_scale = true;
      targets.unique_scale = to_bodies(target->sigma);
    }
    if (const State* target = active_target(n, Constraint::kClassicalScale)) {
      targets.has_classical_scale = true;
      targets.classical_scale = to_bodies(target->kappa);
    }
    return from_bodies(detail::constrained_state(to_bodies(parent_state(n)), inputs, targets));
  }

  // s_k of §6: the Joint's UniqueScale when that channel has more than one key, else (1,1,1).
  Vec3 joint_scale(const SceneNode& joint) const {
    const AnimGroup* g = joint.group;
    if (!g || !g->channels || g->channels->unique_scale.size() <= 1) return {1, 1, 1};
    const LocalTransform local = local_of(joint);
    if (!local.channel_used[static_cast<std::size_t>(Channel::kUniqueScale)]) return {1, 1, 1};
    return local.u;
  }

  const Joint& joint_element(const SceneNode& n) const {
    return scene_.file(n.ref.file).joints()->elements[n.ref.index];
  }

  // §6: the whole chain is solved when its Joint0 comes up (after the ChainRoot, the goal's
  // PositionConstraint target and the plane target).
  State joint0(const SceneNode& n) {
    const IkChain& chain = scene_.chains()[n.chain];
    ChainSolution& sol = solutions_[n.chain];
    sol.root = states_[chain.chain_root];
    const Joint& j0 = joint_element(n);

    IkInput in;
    in.root_position = sol.root.p;
    in.root_rotation = sol.root.Q;
    sol.s0 = joint_scale(n);
    in.length0 = std::max(0.0, static_cast<double>(static_cast<float>(j0.length)) * sol.s0[0]);
    if (chain.joint1 != kNoNode) {
      const SceneNode& n1 = scene_.node(chain.joint1);
      sol.s1 = joint_scale(n1);
      in.length1 = std::max(
          0.0, static_cast<double>(static_cast<float>(joint_element(n1).length)) * sol.s1[0]);
    } else {
      sol.s1 = {1, 1, 1};  // one-joint chain: Joint1 has length 0
      in.length1 = 0;
    }
    // Goal: the Effector's PositionConstraint target, else its own translation as a world
    // position.
    const SceneNode& e = scene_.node(chain.effector);
    if (const State* target = active_target(e, Constraint::kPosition))
      in.goal = target->p;
    else
      in.goal = local_of(e).t;
    // Plane: UpVector when active, else PreferredAxis when active, else root-Z (§8.22).
    if (const State* up = active_target(n, Constraint::kUpVector)) {
      in.plane = PlaneSource::kUpVector;
      in.plane_target = up->p;
    } else if (const State* pref = active_target(n, Constraint::kPreferredAxis)) {
      in.plane = PlaneSource::kPreferredAxis;
      in.plane_target = pref->p;
    }
    in.resplane_axis = vec3(j0.resplane_axis);
    in.bend_down = (j0.joint_type & kJointDown) != 0;
    sol.ik = solve_two_bone(in);

    State s;
    s.p = sol.ik.joint0_position;
    s.Q = s.L = sol.ik.joint0_rotation;
    s.sigma = hadamard(sol.root.sigma, sol.s0);
    s.kappa = sol.root.kappa;
    return s;
  }

  State joint1(const SceneNode& n) const {
    const ChainSolution& sol = solutions_[n.chain];
    State s;
    s.p = sol.ik.joint1_position;
    s.Q = s.L = sol.ik.joint1_rotation;
    s.sigma = hadamard(hadamard(sol.root.sigma, sol.s0), sol.s1);
    s.kappa = sol.root.kappa;
    return s;
  }

  State effector(const SceneNode& n) const {
    const ChainSolution& sol = solutions_[n.chain];
    const Mat3 r_e = local_of(n).R;
    State s;
    s.p = sol.ik.tip;
    s.Q = s.L = sol.ik.joint1_rotation * r_e;
    s.sigma = hadamard(hadamard(sol.root.sigma, sol.s0), sol.s1);
    s.kappa = sol.root.kappa;
    return s;
  }

  const Scene& scene_;
  std::span<const double> frames_;
  std::span<const BlendLayer> layers_;
  std::vector<State> states_;
  std::vector<ChainSolution> solutions_;
};

}  // namespace

std::vector<NodePose> evaluate(const Scene& scene, std::span<const double> file_frames) {
  const BlendLayer layer{&scene, file_frames, 1, {}, {}};
  return Evaluator({&layer, 1}).run();
}

std::vector<NodePose> evaluate_blend(std::span<const BlendLayer> layers) {
  if (layers.empty()) throw std::invalid_argument("reference::evaluate_blend: no layer");
  const Scene& scene = *layers.front().scene;
  for (const BlendLayer& layer : layers) {
    if (layer.scene == nullptr || layer.scene->nodes().size() != scene.nodes().size() ||
        layer.scene->file_count() != scene.file_count() ||
        layer.file_frames.size() != layer.scene->file_count())
      throw std::invalid_argument(
          "reference::evaluate_blend: layers of different rigs (node or file counts differ)");
    if (!layer.mask.empty() && layer.mask.size() != scene.nodes().size())
      throw std::invalid_argument("reference::evaluate_blend: a mask needs a weight per node");
    if (!layer.reference_frames.empty() && layer.reference_frames.size() != scene.file_count())
      throw std::invalid_argument(
          "reference::evaluate_blend: an additive layer needs a reference frame per file");
  }
  if (!layers.front().reference_frames.empty())
    throw std::invalid_argument("reference::evaluate_blend: layer 0 cannot be additive");
  return Evaluator(layers).run();
}

std::vector<NodePose> evaluate(const Scene& scene, double frame) {
  const std::vector<double> frames(scene.file_count(), frame);
  return evaluate(scene, frames);
}

std::vector<double> looped_frames(const Scene& scene, double frame) {
  std::vector<double> frames;
  frames.reserve(scene.file_count());
  for (std::size_t i = 0; i < scene.file_count(); ++i)
    frames.push_back(wrap_time(frame, clip_range(scene.file(i))));
  return frames;
}

}  // namespace reference
}  // namespace niff2
