#include "generate.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "niff2/io.hpp"

namespace niff2::content {
namespace {

constexpr float kPi = 3.14159265358979f;

Bytes be_words(std::initializer_list<u32> ws) {
  BeBytes b;
  b.words(ws);
  return b.data();
}

// Appends a name (NUL-padded, Name::set policy) and returns its index.
u32 add_name(ElementList<Name>& list, std::string_view s, u32 name_tag = tag::kName) {
  Name n;
  n.tag = name_tag;
  n.set(s);
  list.elements.push_back(std::move(n));
  return static_cast<u32>(list.elements.size() - 1);
}

template <class L>
L& need_list(File& f) {
  return *f.find<L>();  // the generators always start from a file that has every list
}

// The generators' random source, with the helpers they need.
class Rng : public SplitMix64 {
 public:
  using SplitMix64::SplitMix64;
  bool chance(u32 num, u32 den) { return below(den) < num; }
  float uniform(float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>(next() >> 40) / 16777216.0f;
  }
  template <class T>
  T pick(std::initializer_list<T> choices) {
    return *(choices.begin() + below(choices.size()));
  }
};

// ---- the demo scene ---------------------------------------------------------------------------

template <std::size_t N, class Curve>
std::vector<Key<N>> hermite_keys(std::size_t count, Curve curve) {
  std::vector<Key<N>> keys(count);
  for (std::size_t k = 0; k < count; ++k) {
    keys[k].interpolation = interp::kHermite;
    keys[k].key = static_cast<u32>(10 * k);
    const float t = static_cast<float>(10 * k);
    for (std::size_t c = 0; c < N; ++c) {
      const auto [value, slope] = curve(c, t);
      keys[k].value[c] = value;
      keys[k].differential[c] = k + 1 == count ? 0.0f : slope;
    }
  }
  return keys;
}

}  // namespace

// ---- empty lists and minimal files -----------------------------------------------------------

List make_empty_list(u32 list_tag, bool niff2) {
  switch (list_tag) {
    case tag::kSceneList: {
      SceneList s;
      if (niff2) s.niff2 = SceneNiff2{};
      return s;
    }
    case tag::kObjList:
      return ObjList{};
    case tag::kAnimList:
      return AnimList{};
    case tag::kNameList:
      return NameList{};
    case tag::kChainRootList:
      return ChainRootList{};
    case tag::kJointList:
      return JointList{};
    case tag::kEffectorList:
      return EffectorList{};
    case tag::kExternalNameList:
      return ExternalNameList{};
    case tag::kColorList:
    case tag::kVectorList:
      return OpaqueList{list_tag, be_words({list_tag, 28, 28, 0, 0, 0, 0})};
    default:
      return OpaqueList{list_tag, be_words({list_tag, 24, 24, 0, 0, 0})};
  }
}

File make_minimal_niff2() {
  File f;
  f.header.version = 0x02000200;  // maker 0x02, tool 0x00, NIFF 2.00
  f.header.niff2_list_num_byte.emplace();
  for (u32 t : kListTagPhysicalOrder) f.lists.push_back(make_empty_list(t, true));
  finalize_sizes(f);
  return f;
}

File make_minimal_niff1() {
  File f;
  f.header.version = 0x02000100;  // NIFF 1.00
  for (std::size_t i = 0; i < kNiff1ListCount; ++i)
    f.lists.push_back(make_empty_list(kListTagPhysicalOrder[i], false));
  finalize_sizes(f);
  return f;
}

File make_demo_file(std::size_t objs, std::size_t keys) {
  objs = std::max<std::size_t>(objs, 1);
  keys = std::max<std::size_t>(keys, 1);
  File f = make_minimal_niff2();
  auto& scene = need_list<SceneList>(f);
  auto& obj_list = need_list<ObjList>(f);
  auto& anim_list = need_list<AnimList>(f);
  auto& names = need_list<NameList>(f);

  scene.name_index = add_name(names, "demo_scene");
  scene.obj_links = {0};
  for (std::size_t i = 0; i < objs; ++i) {
    Obj o;
    o.name_index = add_name(names, "obj" + std::to_string(i));
    o.anim_link = static_cast<u32>(i);
    o.niff2 = ObjNiff2{};
    if (i > 0) {
      o.parent_link = static_cast<u32>((i - 1) / 2);
      obj_list.elements[(i - 1) / 2].child_links.push_back(static_cast<u32>(i));
    }
    obj_list.elements.push_back(std::move(o));
  }
  for (std::size_t i = 0; i < objs; ++i) {
    const bool constrained = objs >= 2 && i + 1 == objs;
    const float amp = 0.1f * static_cast<float>(i + 1);
    auto wave = [amp](float phase) {
      return [amp, phase](std::size_t c, float t) {
        const float w = 0.05f * static_cast<float>(c + 1);
        return std::pair<float, float>{amp * std::sin(w * t + phase),
                                       amp * w * std::cos(w * t + phase)};
      };
    };
    AnimGroup g;
    g.name_index = add_name(names, "obj" + std::to_string(i) + "_anim");
    ChannelBlock b;
    b.rotate_x = hermite_keys<1>(keys, wave(0.0f));
    if (!constrained) {  // OrientationConstraint excludes RotateY and RotateZ (§6.2)
      b.rotate_y = hermite_keys<1>(keys, wave(1.0f));
      b.rotate_z = hermite_keys<1>(keys, wave(2.0f));
    }
    b.translation = hermite_keys<3>(keys, [i](std::size_t c, float t) {
      const float base = c == 1 ? 2.0f * static_cast<float>(i) : 0.0f;
      return std::pair<float, float>{base + 0.02f * t * static_cast<float>(c),
                                     0.02f * static_cast<float>(c)};
    });
    b.unique_scale = hermite_keys<3>(keys, [](std::size_t, float t) {
      return std::pair<float, float>{1.0f + 0.01f * t, 0.01f};
    });
    for (int c = 0; c < kChannelCount; ++c)
      if (b.key_count(static_cast<Channel>(c)) > 0)
        b.use_animation_channel |= channel_bit(static_cast<Channel>(c));
    if (constrained) {
      b.use_animation_channel |= constraint_bit(Constraint::kOrientation);
      b.targets[static_cast<int>(Constraint::kOrientation)] = {tag::kObjList, 0};
    }
    g.channels = std::move(b);
    anim_list.elements.push_back(std::move(g));
  }
  finalize_sizes(f);
  return f;
}

// ---- random files -----------------------------------------------------------------------------

namespace {

struct NodeKey {
  u32 kind;  // list tag: TAG_OBJ_LIST, TAG_CHAIN_ROOT_LIST, TAG_JOINT_LIST, TAG_EFFECTOR_LIST
  u32 index;
};

enum class Role { kObj, kChainRoot, kJoint0, kJoint1, kEffector };

class RandomBuilder {
 public:
  explicit RandomBuilder(std::uint64_t seed)
      : rng_(seed),
        file_(make_minimal_niff2()),
        scene_(need_list<SceneList>(file_)),
        objs_(need_list<ObjList>(file_)),
        anims_(need_list<AnimList>(file_)),
        names_(need_list<NameList>(file_)),
        roots_(need_list<ChainRootList>(file_)),
        joints_(need_list<JointList>(file_)),
        effectors_(need_list<EffectorList>(file_)),
        externals_(need_list<ExternalNameList>(file_)) {}

  File build() {
    ext_files_ = 1 + rng_.below(2);
    ext_objs_ = 1 + rng_.below(3);
    for (u32 i = 0; i < ext_files_; ++i)
      add_name(externals_, "lib" + std::to_string(i) + ".niff", tag::kExternalName);
    for (u32 i = 0; i < ext_objs_; ++i)
      add_name(externals_, "Ext" + std::to_string(i), tag::kExternalName);
    scene_.name_index = name("scene");
    scene_.cfg = rng_.below(2);

    // Creation order is the dependency order: every link (parent, constraint target, billboard
    // Obj, IK input) points at a node made earlier, so there is no cycle.
    std::vector<std::uint8_t> is_chain(2 + rng_.below(5), 0);  // Objs
    is_chain.resize(is_chain.size() + rng_.below(3), 1);       // chains
    for (std::size_t i = is_chain.size() - 1; i > 1; --i)      // shuffle all but the first Obj
      std::swap(is_chain[i], is_chain[1 + rng_.below(i)]);
    for (std::uint8_t chain : is_chain) {
      if (chain) {
        add_chain();
      } else {
        add_obj();
      }
    }

    SceneNiff2& x = *scene_.niff2;
    for (auto* refs : {&x.external_objs, &x.external_envs, &x.external_cams, &x.external_lights})
      if (rng_.chance(1, 4)) refs->push_back(ext_ref());
    finalize_sizes(file_);
    return std::move(file_);
  }

 private:
  u32 name(const std::string& s) {
    Name n;
    if (s.size() % 4 == 0 && rng_.chance(1, 3)) {
      n.text.assign(s.begin(), s.end());  // a multiple of 4 needs no NUL (§10)
    } else {
      n.set(s);
    }
    names_.elements.push_back(std::move(n));
    return static_cast<u32>(names_.elements.size() - 1);
  }

  ExternalRef ext_ref() { return {rng_.below(ext_files_), ext_files_ + rng_.below(ext_objs_)}; }

  Float32 value(float lo, float hi) {
    return rng_.chance(1, 16) ? Float32(-0.0f) : Float32(rng_.uniform(lo, hi));
  }
  Vec3f vec3(float lo, float hi) { return {value(lo, hi), value(lo, hi), value(lo, hi)}; }

  bool unique_mode(NodeKey n) const {
    switch (n.kind) {
      case tag::kObjList:
        return obj_unique_[n.index];
      case tag::kChainRootList:
        return chain_unique_[n.index];
      case tag::kJointList:
        return chain_unique_[n.index / 2];  // two joints per chain
      default:
        return chain_unique_[n.index];  // one effector per chain
    }
  }

  void add_obj() {
    const u32 idx = static_cast<u32>(objs_.elements.size());
    Obj o;
    o.name_index = name("obj" + std::to_string(idx));
    ObjNiff2 x;
    x.render_cycle_type_for_fog = rng_.below(3);
    x.render_pri_for_fog = rng_.below(3);
    if (rng_.chance(1, 4)) x.external_lods.push_back({Float32(rng_.uniform(10, 200)), ext_ref()});
    if (rng_.chance(1, 4)) x.external_objs.push_back(ext_ref());
    o.niff2 = std::move(x);
    bool unique = rng_.chance(1, 2);
    if (idx == 0 || rng_.chance(1, 4)) {
      scene_.obj_links.push_back(idx);
    } else {
      const NodeKey host = created_[rng_.below(created_.size())];
      unique = unique_mode(host);
      switch (host.kind) {
        case tag::kObjList: {
          Obj& parent = objs_.elements[host.index];
          parent.child_links.push_back(idx);
          if (rng_.chance(1, 3)) parent.lods.push_back({Float32(rng_.uniform(5, 100)), idx});
          o.parent_link = host.index;
          break;
        }
        case tag::kChainRootList:
          roots_.elements[host.index].obj_index.push_back(idx);
          break;
        case tag::kJointList:
          joints_.elements[host.index].obj_index.push_back(idx);
          break;
        default:
          effectors_.elements[host.index].obj_index.push_back(idx);
          break;
      }
    }
    o.anim_link = rng_.chance(1, 6) ? kNone : make_group(Role::kObj, unique);
    objs_.elements.push_back(std::move(o));
    obj_unique_.push_back(unique);
    created_.push_back({tag::kObjList, idx});
  }

  template <class Node>
  void maybe_external_obj(Node& node) {
    if (rng_.chance(1, 4)) node.external_objs.push_back(ext_ref());
  }

  void add_chain() {
    const u32 c = static_cast<u32>(roots_.elements.size());
    const u32 j0 = static_cast<u32>(joints_.elements.size());
    const u32 e = static_cast<u32>(effectors_.elements.size());
    bool unique = rng_.chance(1, 2);
    if (rng_.chance(3, 4)) {
      const u32 host = rng_.below(objs_.elements.size());
      objs_.elements[host].niff2->chain_root_links.push_back(c);
      unique = obj_unique_[host];
    } else {
      scene_.niff2->chain_root_links.push_back(c);
    }
    chain_unique_.push_back(unique);

    ChainRoot r;
    r.name_index = name("chain" + std::to_string(c));
    r.joint_index = j0;
    r.anim_index = make_group(Role::kChainRoot, unique);
    maybe_external_obj(r);

    const u32 down = rng_.chance(1, 2) ? kJointDown : 0;
    Joint first;
    first.name_index = name("chain" + std::to_string(c) + "_j0");
    first.joint_type = down;
    first.length = rng_.uniform(0.5f, 4.0f);
    if (rng_.chance(1, 2))
      first.resplane_axis = {Float32(0.0f), Float32(rng_.uniform(-1, 1)),
                             Float32(rng_.uniform(0.2f, 1))};
    first.joint_index = j0 + 1;
    first.anim_index = make_group(Role::kJoint0, unique);
    maybe_external_obj(first);

    Joint second;
    second.name_index = name("chain" + std::to_string(c) + "_j1");
    second.joint_type = kJointSecond | down;
    second.length = rng_.uniform(0.5f, 4.0f);
    second.effector_index = e;
    second.anim_index = make_group(Role::kJoint1, unique);

    Effector eff;
    eff.name_index = name("chain" + std::to_string(c) + "_eff");
    eff.type = 1;
    eff.anim_index = make_group(Role::kEffector, unique);
    maybe_external_obj(eff);

    roots_.elements.push_back(std::move(r));
    joints_.elements.push_back(std::move(first));
    joints_.elements.push_back(std::move(second));
    effectors_.elements.push_back(std::move(eff));
    created_.push_back({tag::kChainRootList, c});
    created_.push_back({tag::kJointList, j0});
    created_.push_back({tag::kJointList, j0 + 1});
    created_.push_back({tag::kEffectorList, e});
  }

  AnimTransform transform() {
    AnimTransform t;
    t.translate = vec3(-5, 5);
    t.rotate = vec3(-kPi, kPi);
    t.scale = {Float32(rng_.uniform(0.5f, 2)), Float32(rng_.uniform(0.5f, 2)),
               Float32(rng_.uniform(0.5f, 2))};
    return t;
  }

  // NIFF 1.0 records; false when no record type fits (unique mode without an earlier Obj).
  bool fill_records(AnimGroup& g, bool unique) {
    std::vector<AnimType> types;
    if (!unique) types = {AnimType::kStatic, AnimType::kFull, AnimType::kKey};
    if (!objs_.elements.empty()) types.push_back(AnimType::kBillboardObj);  // no scale: neutral
    if (types.empty()) return false;
    const AnimType type = types[rng_.below(types.size())];
    g.anim_type = static_cast<u32>(type);
    switch (type) {
      case AnimType::kStatic:
        g.frame_rate = rng_.pick<u32>({0, 1, 30});
        g.records.push_back({tag::kAnimStatic, 0, transform(), {}, 0});
        break;
      case AnimType::kFull: {
        g.frame_rate = 2;
        const u32 n = 2 + rng_.below(5);
        for (u32 i = 0; i < n; ++i) g.records.push_back({tag::kAnimFull, i, transform(), {}, 0});
        break;
      }
      case AnimType::kKey: {
        const u32 n = 2 + rng_.below(4);
        u32 key = rng_.below(3);
        for (u32 i = 0; i < n; ++i) {
          AnimKeyBody k;
          k.key = key;
          key += 1 + rng_.below(8);
          k.next_key = i + 1 == n ? kNone : key;
          k.interpolation = rng_.pick<u32>({interp1::kStatic, interp1::kLinear, interp1::kSlowIn,
                                            interp1::kSlowOut, interp1::kSlow});
          k.transform = transform();
          g.records.push_back({tag::kAnimKey, i, k, {}, 0});
        }
        break;
      }
      case AnimType::kBillboardObj: {
        g.frame_rate = 0;
        const std::size_t n = objs_.elements.size();  // Objs made before this group's node
        g.records.push_back(
            {tag::kAnimBillboardObj, 0, AnimBillboardBody{rng_.below(n), rng_.below(n)}, {}, 0});
        break;
      }
    }
    return true;
  }

  template <std::size_t N, class Value>
  std::vector<Key<N>> keys(Value make_value, float slope) {
    const u32 style = rng_.below(5);  // CONST, FULL, LINEAR, HERMITE, or mixed per key
    const u32 count = 1 + rng_.below(style == interp::kFull ? 6 : 4);
    std::vector<Key<N>> out(count);
    u32 key = rng_.below(3);
    for (u32 i = 0; i < count; ++i) {
      Key<N>& k = out[i];
      k.interpolation = style < 4 ? style : rng_.below(4);
      k.key = key;
      key += style == interp::kFull ? 1 : 1 + rng_.below(8);
      k.value = make_value();
      if (k.interpolation == interp::kHermite && i + 1 < count)
        for (auto& d : k.differential) d = rng_.uniform(-slope, slope);
    }
    return out;
  }

  std::array<float, 3> unit_vector() {
    for (;;) {
      const std::array<float, 3> v{rng_.uniform(-1, 1), rng_.uniform(-1, 1), rng_.uniform(-1, 1)};
      const float n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      if (n > 0.1f && n <= 1.0f) return {v[0] / n, v[1] / n, v[2] / n};
    }
  }

  std::array<Float32, 4> axis_angle() {
    const auto a = unit_vector();
    return {a[0], a[1], a[2], rng_.uniform(-kPi, kPi)};
  }

  // The X and Y columns of a random rotation (orthonormal).
  std::array<Float32, 6> orientation_xy() {
    const auto x = unit_vector();
    auto y = unit_vector();
    const float d = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    for (int i = 0; i < 3; ++i) y[i] -= d * x[i];
    const float n = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
    if (n < 1e-3f) return {1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f};
    return {x[0], x[1], x[2], y[0] / n, y[1] / n, y[2] / n};
  }

  void set_target(ChannelBlock& b, Constraint slot) {
    const int k = static_cast<int>(slot);
    b.use_animation_channel |= constraint_bit(slot);
    if (created_.empty() || rng_.chance(1, 4)) {
      b.external[k] = ext_ref();  // kind and index stay 0xffffffff
    } else {
      const NodeKey t = created_[rng_.below(created_.size())];
      b.targets[k] = {t.kind, t.index};
    }
  }

  u32 make_group(Role role, bool unique) {
    const u32 idx = static_cast<u32>(anims_.elements.size());
    AnimGroup g;
    g.name_index = name("anim" + std::to_string(idx));
    g.rot_order = rng_.pick<u32>({rot_order::kXYZ, rot_order::kXZY, rot_order::kYXZ,
                                  rot_order::kYZX, rot_order::kZXY, rot_order::kZYX});
    g.loop = rng_.below(3);
    ChannelBlock b;
    const bool ordinary = role == Role::kObj || role == Role::kChainRoot;
    const bool niff1 = ordinary && rng_.chance(1, 3) && fill_records(g, unique);

    std::array<bool, kConstraintCount> on{};
    auto set = [&on](Constraint c) { on[static_cast<int>(c)] = true; };
    if (ordinary) {
      if (rng_.chance(1, 4)) set(Constraint::kPosition);
      switch (rng_.below(11)) {
        case 4:
          set(Constraint::kOrientation);
          break;
        case 5:
          set(Constraint::kDirection);
          break;
        case 6:
          set(Constraint::kUpVector);
          break;
        case 7:
          set(Constraint::kPreferredAxis);
          break;
        case 8:  // aim pairs: primary and secondary (SEMANTICS §4.2)
          set(Constraint::kDirection);
          set(Constraint::kUpVector);
          break;
        case 9:
          set(Constraint::kUpVector);
          set(Constraint::kPreferredAxis);
          break;
        case 10:
          set(Constraint::kDirection);
          set(Constraint::kPreferredAxis);
          break;
        default:
          break;
      }
      if (rng_.chance(1, 5)) set(unique ? Constraint::kUniqueScale : Constraint::kClassicalScale);
    } else if (role == Role::kJoint0) {
      const u32 r = rng_.below(3);
      if (r == 1) set(Constraint::kUpVector);
      if (r == 2) set(Constraint::kPreferredAxis);
    } else if (role == Role::kEffector) {
      if (rng_.chance(1, 2)) set(Constraint::kPosition);
    }
    for (int k = 0; k < kConstraintCount; ++k)
      if (on[k]) set_target(b, static_cast<Constraint>(k));

    if (!niff1) {
      auto is_on = [&on](Constraint c) { return on[static_cast<int>(c)]; };
      // Euler channels each rotation constraint leaves usable (§6.2): X, Y, Z bits.
      u32 euler = 0b111;
      if (is_on(Constraint::kOrientation)) euler &= 0b001;
      if (is_on(Constraint::kDirection)) euler &= 0b100;
      if (is_on(Constraint::kUpVector)) euler &= 0b010;
      if (is_on(Constraint::kPreferredAxis)) euler &= 0b100;
      const bool rot_cns = is_on(Constraint::kOrientation) || is_on(Constraint::kDirection) ||
                           is_on(Constraint::kUpVector) || is_on(Constraint::kPreferredAxis);
      const u32 rep = rot_cns ? 2 : rng_.below(5);  // none, RotateAxis, Euler, Euler, XY
      auto angle = [this] { return std::array<Float32, 1>{value(-kPi, kPi)}; };
      if (rep == 1) b.rotate_axis = keys<4>([this] { return axis_angle(); }, 0.1f);
      if (rep == 4) b.orientation_xy = keys<6>([this] { return orientation_xy(); }, 0.1f);
      if (rep == 2 || rep == 3) {
        u32 chosen = euler & static_cast<u32>(rng_.below(8));
        if (chosen == 0 && !rot_cns) chosen = 1u << rng_.below(3);
        if (chosen & 0b001) b.rotate_x = keys<1>(angle, 0.2f);
        if (chosen & 0b010) b.rotate_y = keys<1>(angle, 0.2f);
        if (chosen & 0b100) b.rotate_z = keys<1>(angle, 0.2f);
      }
      if (!is_on(Constraint::kPosition) && rng_.chance(3, 4))
        b.translation = keys<3>([this] { return vec3(-10, 10); }, 0.5f);
      if (!is_on(Constraint::kUniqueScale) && !is_on(Constraint::kClassicalScale)) {
        auto scale = [this] {
          return Vec3f{rng_.uniform(0.25f, 3), rng_.uniform(0.25f, 3), rng_.uniform(0.25f, 3)};
        };
        if (unique && rng_.chance(3, 4)) b.unique_scale = keys<3>(scale, 0.1f);
        if (!unique && rng_.chance(1, 2)) b.classical_scale = keys<3>(scale, 0.1f);
      }
      for (int c = 0; c < kChannelCount; ++c)
        if (b.key_count(static_cast<Channel>(c)) > 0)
          b.use_animation_channel |= channel_bit(static_cast<Channel>(c));
    }
    g.channels = std::move(b);
    anims_.elements.push_back(std::move(g));
    return idx;
  }

  Rng rng_;
  File file_;
  SceneList& scene_;
  ObjList& objs_;
  AnimList& anims_;
  NameList& names_;
  ChainRootList& roots_;
  JointList& joints_;
  EffectorList& effectors_;
  ExternalNameList& externals_;
  u32 ext_files_ = 1, ext_objs_ = 1;
  std::vector<NodeKey> created_;
  std::vector<bool> obj_unique_, chain_unique_;
};

}  // namespace

File make_random_file(std::uint64_t seed) {
  return RandomBuilder(seed).build();
}

// ---- offsets ----------------------------------------------------------------------------------

namespace {
void clear_element(Obj& o) {
  o.offset = 0;
}
void clear_element(Name& n) {
  n.offset = 0;
}
void clear_element(ChainRoot& r) {
  r.offset = 0;
}
void clear_element(Joint& j) {
  j.offset = 0;
}
void clear_element(Effector& e) {
  e.offset = 0;
}
void clear_element(AnimGroup& g) {
  g.offset = 0;
  for (auto& r : g.records) r.offset = 0;
  if (g.channels) g.channels->offset = 0;
}
}  // namespace

void clear_offsets(File& file) {
  for (auto& list : file.lists) {
    std::visit(
        [](auto& l) {
          using T = std::decay_t<decltype(l)>;
          if constexpr (std::is_same_v<T, OpaqueList> || std::is_same_v<T, SceneList>) {
            l.offset = 0;
          } else {
            l.frame.offset = 0;
            for (auto& e : l.elements) clear_element(e);
          }
        },
        list);
  }
}

// ---- big-endian bytes ---------------------------------------------------------------------

std::uint32_t load_be32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
         (std::uint32_t{b[at + 2]} << 8) | std::uint32_t{b[at + 3]};
}

void store_be32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

// ---- BeBytes ----------------------------------------------------------------------------------

BeBytes& BeBytes::u32_word(std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    data_.push_back(static_cast<std::uint8_t>(v >> shift));
  return *this;
}

BeBytes& BeBytes::words(std::initializer_list<std::uint32_t> vs) {
  for (std::uint32_t v : vs) u32_word(v);
  return *this;
}

BeBytes& BeBytes::f32(float f) {
  return u32_word(std::bit_cast<std::uint32_t>(f));
}

BeBytes& BeBytes::bytes(const std::vector<std::uint8_t>& b) {
  data_.insert(data_.end(), b.begin(), b.end());
  return *this;
}

BeBytes& BeBytes::text(const char* s) {
  for (; *s; ++s) data_.push_back(static_cast<std::uint8_t>(*s));
  return *this;
}

void BeBytes::patch(std::size_t at, std::uint32_t v) {
  store_be32(data_, at, v);
}

BeBytes be_niff2_header(std::uint32_t version) {
  BeBytes h;
  h.words({version, 0, 0, 136});
  for (int i = 0; i < 19; ++i) h.u32_word(0);
  h.words({36, 0});
  for (int i = 0; i < 9; ++i) h.u32_word(0);
  return h;
}

BeBytes be_element_list(std::uint32_t list_tag, const std::vector<BeBytes>& elements,
                        const BeBytes& trailer, std::uint32_t neb_word, std::uint32_t ueb_word) {
  std::size_t total = 24 + 4 * elements.size() + trailer.size();
  for (const auto& e : elements) total += e.size();
  BeBytes b;
  b.words({list_tag, static_cast<u32>(24 + 4 * elements.size()), static_cast<u32>(total),
           static_cast<u32>(elements.size()), neb_word, ueb_word});
  for (const auto& e : elements) b.u32_word(static_cast<u32>(e.size()));
  for (const auto& e : elements) b.append(e);
  b.append(trailer);
  return b;
}

std::vector<std::uint8_t> be_file(BeBytes header, const std::vector<BeBytes>& lists) {
  for (const auto& l : lists) header.append(l);
  header.patch(4, static_cast<u32>(header.size()));
  return header.data();
}

}  // namespace niff2::content
