#include "model_builder.hpp"

#include <utility>

namespace niff2::content {

namespace {

template <std::size_t N>
Key<N> make_key(u32 frame, const std::array<float, N>& value, u32 interpolation,
                const std::array<float, N>& differential) {
  Key<N> k;
  k.interpolation = interpolation;
  k.key = frame;
  for (std::size_t i = 0; i < N; ++i) {
    k.value[i] = Float32(value[i]);
    k.differential[i] = Float32(differential[i]);
  }
  return k;
}

Vec3f vec3f(const F3& v) {
  return {Float32(v[0]), Float32(v[1]), Float32(v[2])};
}

AnimTransform transform(const F3& t, const F3& r, const F3& s) {
  AnimTransform tr;
  tr.translate = vec3f(t);
  tr.rotate = vec3f(r);
  tr.scale = vec3f(s);
  return tr;
}

}  // namespace

// ---- ModelBuilder -----------------------------------------------------------------------------

ModelBuilder::ModelBuilder() {
  file_.header.niff2_list_num_byte = std::array<u32, kNiff2ListCount>{};
  SceneList scene;
  scene.niff2 = SceneNiff2{};
  file_.lists.emplace_back(std::move(scene));
  file_.lists.emplace_back(ObjList{});
  file_.lists.emplace_back(AnimList{});
  file_.lists.emplace_back(NameList{});
  file_.lists.emplace_back(ChainRootList{});
  file_.lists.emplace_back(JointList{});
  file_.lists.emplace_back(EffectorList{});
  file_.lists.emplace_back(ExternalNameList{});
}

ObjList& ModelBuilder::objs() {
  return *file_.find<ObjList>();
}
AnimList& ModelBuilder::anims() {
  return *file_.find<AnimList>();
}
NameList& ModelBuilder::names() {
  return *file_.find<NameList>();
}
ChainRootList& ModelBuilder::chain_roots() {
  return *file_.find<ChainRootList>();
}
JointList& ModelBuilder::joints() {
  return *file_.find<JointList>();
}
EffectorList& ModelBuilder::effectors() {
  return *file_.find<EffectorList>();
}
ExternalNameList& ModelBuilder::external_names() {
  return *file_.find<ExternalNameList>();
}
SceneList& ModelBuilder::scene() {
  return *file_.find<SceneList>();
}

u32 ModelBuilder::name(std::string_view text) {
  auto& list = names().elements;
  Name n;
  n.index = static_cast<u32>(list.size());
  n.set(text);
  list.push_back(std::move(n));
  return static_cast<u32>(list.size() - 1);
}

u32 ModelBuilder::external_name(std::string_view text) {
  auto& list = external_names().elements;
  for (u32 i = 0; i < list.size(); ++i)
    if (list[i].str() == text) return i;
  Name n;
  n.tag = tag::kExternalName;
  n.index = static_cast<u32>(list.size());
  n.set(text);
  list.push_back(std::move(n));
  return static_cast<u32>(list.size() - 1);
}

ObjBuilder ModelBuilder::obj(std::string_view name_text) {
  auto& list = objs().elements;
  Obj o;
  o.index = static_cast<u32>(list.size());
  if (!name_text.empty()) o.name_index = name(name_text);
  o.niff2 = ObjNiff2{};
  list.push_back(std::move(o));
  return {*this, static_cast<u32>(list.size() - 1)};
}

GroupBuilder ModelBuilder::group(std::string_view name_text) {
  auto& list = anims().elements;
  AnimGroup g;
  g.index = static_cast<u32>(list.size());
  if (!name_text.empty()) g.name_index = name(name_text);
  g.channels = ChannelBlock{};
  list.push_back(std::move(g));
  return {*this, static_cast<u32>(list.size() - 1)};
}

ChainRootBuilder ModelBuilder::chain_root(std::string_view name_text) {
  auto& list = chain_roots().elements;
  ChainRoot c;
  c.index = static_cast<u32>(list.size());
  if (!name_text.empty()) c.name_index = name(name_text);
  list.push_back(std::move(c));
  return {*this, static_cast<u32>(list.size() - 1)};
}

JointBuilder ModelBuilder::joint(float length, std::string_view name_text) {
  auto& list = joints().elements;
  Joint j;
  j.index = static_cast<u32>(list.size());
  j.length = Float32(length);
  if (!name_text.empty()) j.name_index = name(name_text);
  list.push_back(std::move(j));
  return {*this, static_cast<u32>(list.size() - 1)};
}

EffectorBuilder ModelBuilder::effector(std::string_view name_text) {
  auto& list = effectors().elements;
  Effector e;
  e.index = static_cast<u32>(list.size());
  if (!name_text.empty()) e.name_index = name(name_text);
  list.push_back(std::move(e));
  return {*this, static_cast<u32>(list.size() - 1)};
}

ModelBuilder& ModelBuilder::scene_chain_root(u32 chain_root_index) {
  scene().niff2->chain_root_links.push_back(chain_root_index);
  return *this;
}

// ---- GroupBuilder -----------------------------------------------------------------------------

AnimGroup& GroupBuilder::raw() const {
  return model_->anims().elements[index_];
}

ChannelBlock& GroupBuilder::channels() const {
  AnimGroup& g = raw();
  if (!g.channels) g.channels = ChannelBlock{};
  return *g.channels;
}

GroupBuilder& GroupBuilder::translation(float x, float y, float z) {
  return translation_key(0, {x, y, z}, interp::kConst);
}
GroupBuilder& GroupBuilder::translation_key(u32 frame, F3 value, u32 interpolation,
                                            F3 differential) {
  channels().translation.push_back(make_key<3>(frame, value, interpolation, differential));
  channels().use_animation_channel |= channel_bit(Channel::kTranslation);
  return *this;
}
GroupBuilder& GroupBuilder::unique_scale(float x, float y, float z) {
  return unique_scale_key(0, {x, y, z}, interp::kConst);
}
GroupBuilder& GroupBuilder::unique_scale_key(u32 frame, F3 value, u32 interpolation,
                                             F3 differential) {
  channels().unique_scale.push_back(make_key<3>(frame, value, interpolation, differential));
  channels().use_animation_channel |= channel_bit(Channel::kUniqueScale);
  return *this;
}
GroupBuilder& GroupBuilder::classical_scale(float x, float y, float z) {
  return classical_scale_key(0, {x, y, z}, interp::kConst);
}
GroupBuilder& GroupBuilder::classical_scale_key(u32 frame, F3 value, u32 interpolation,
                                                F3 differential) {
  channels().classical_scale.push_back(make_key<3>(frame, value, interpolation, differential));
  channels().use_animation_channel |= channel_bit(Channel::kClassicalScale);
  return *this;
}
GroupBuilder& GroupBuilder::rotate_x(float angle) {
  return rotate_x_key(0, angle, interp::kConst);
}
GroupBuilder& GroupBuilder::rotate_y(float angle) {
  return rotate_y_key(0, angle, interp::kConst);
}
GroupBuilder& GroupBuilder::rotate_z(float angle) {
  return rotate_z_key(0, angle, interp::kConst);
}
GroupBuilder& GroupBuilder::rotate_x_key(u32 frame, float angle, u32 interpolation,
                                         float differential) {
  channels().rotate_x.push_back(make_key<1>(frame, {angle}, interpolation, {differential}));
  channels().use_animation_channel |= channel_bit(Channel::kRotateX);
  return *this;
}
GroupBuilder& GroupBuilder::rotate_y_key(u32 frame, float angle, u32 interpolation,
                                         float differential) {
  channels().rotate_y.push_back(make_key<1>(frame, {angle}, interpolation, {differential}));
  channels().use_animation_channel |= channel_bit(Channel::kRotateY);
  return *this;
}
GroupBuilder& GroupBuilder::rotate_z_key(u32 frame, float angle, u32 interpolation,
                                         float differential) {
  channels().rotate_z.push_back(make_key<1>(frame, {angle}, interpolation, {differential}));
  channels().use_animation_channel |= channel_bit(Channel::kRotateZ);
  return *this;
}
GroupBuilder& GroupBuilder::rotate_axis(F3 axis, float angle) {
  channels().rotate_axis.push_back(
      make_key<4>(0, {axis[0], axis[1], axis[2], angle}, interp::kConst, {0, 0, 0, 0}));
  channels().use_animation_channel |= channel_bit(Channel::kRotateAxis);
  return *this;
}
GroupBuilder& GroupBuilder::orientation_xy(F3 x, F3 y) {
  return orientation_xy_key(0, x, y, interp::kConst);
}
GroupBuilder& GroupBuilder::orientation_xy_key(u32 frame, F3 x, F3 y, u32 interpolation) {
  channels().orientation_xy.push_back(
      make_key<6>(frame, {x[0], x[1], x[2], y[0], y[1], y[2]}, interpolation, {0, 0, 0, 0, 0, 0}));
  channels().use_animation_channel |= channel_bit(Channel::kOrientationXY);
  return *this;
}
GroupBuilder& GroupBuilder::rot_order(u32 order) {
  raw().rot_order = order;
  return *this;
}

GroupBuilder& GroupBuilder::constraint(Constraint slot, NodeList list, u32 index) {
  return constraint_raw(slot, node_list_tag(list), index);
}
GroupBuilder& GroupBuilder::constraint_raw(Constraint slot, u32 kind, u32 index) {
  ChannelBlock& cb = channels();
  cb.targets[static_cast<std::size_t>(slot)] = ConstraintTarget{kind, index};
  cb.use_animation_channel |= constraint_bit(slot);
  return *this;
}
GroupBuilder& GroupBuilder::external(Constraint slot, std::string_view file_name,
                                     std::string_view obj_name) {
  const u32 f = model_->external_name(file_name);
  const u32 o = model_->external_name(obj_name);
  return external_raw(slot, f, o);
}
GroupBuilder& GroupBuilder::external_raw(Constraint slot, u32 file_name_index, u32 name_index) {
  ChannelBlock& cb = channels();
  cb.targets[static_cast<std::size_t>(slot)] = ConstraintTarget{kNone, kNone};
  cb.external[static_cast<std::size_t>(slot)] = ExternalRef{file_name_index, name_index};
  cb.use_animation_channel |= constraint_bit(slot);
  return *this;
}
GroupBuilder& GroupBuilder::use_bits(u32 use_animation_channel) {
  channels().use_animation_channel = use_animation_channel;
  return *this;
}

GroupBuilder& GroupBuilder::niff1_static(F3 t, F3 r, F3 s) {
  AnimGroup& g = raw();
  g.anim_type = static_cast<u32>(AnimType::kStatic);
  AnimRecord rec;
  rec.tag = tag::kAnimStatic;
  rec.index = static_cast<u32>(g.records.size());
  rec.body = transform(t, r, s);
  g.records.push_back(std::move(rec));
  return *this;
}
GroupBuilder& GroupBuilder::niff1_full(F3 t, F3 r, F3 s) {
  AnimGroup& g = raw();
  g.anim_type = static_cast<u32>(AnimType::kFull);
  AnimRecord rec;
  rec.tag = tag::kAnimFull;
  rec.index = static_cast<u32>(g.records.size());
  rec.body = transform(t, r, s);
  g.records.push_back(std::move(rec));
  return *this;
}
GroupBuilder& GroupBuilder::niff1_key(u32 frame, F3 t, F3 r, F3 s, u32 interpolation) {
  AnimGroup& g = raw();
  g.anim_type = static_cast<u32>(AnimType::kKey);
  AnimRecord rec;
  rec.tag = tag::kAnimKey;
  rec.index = static_cast<u32>(g.records.size());
  AnimKeyBody body;
  body.key = frame;
  body.interpolation = interpolation;
  body.transform = transform(t, r, s);
  rec.body = body;
  g.records.push_back(std::move(rec));
  return *this;
}
GroupBuilder& GroupBuilder::billboard(u32 lookat_obj, u32 upper_obj) {
  AnimGroup& g = raw();
  g.anim_type = static_cast<u32>(AnimType::kBillboardObj);
  AnimRecord rec;
  rec.tag = tag::kAnimBillboardObj;
  rec.index = static_cast<u32>(g.records.size());
  rec.body = AnimBillboardBody{lookat_obj, upper_obj};
  g.records.push_back(std::move(rec));
  return *this;
}

// ---- node builders ----------------------------------------------------------------------------

Obj& ObjBuilder::raw() const {
  return model_->objs().elements[index_];
}
ObjBuilder& ObjBuilder::anim(u32 group) {
  raw().anim_link = group;
  return *this;
}
ObjBuilder& ObjBuilder::parent(u32 obj) {
  raw().parent_link = obj;
  return *this;
}
ObjBuilder& ObjBuilder::child(u32 obj) {
  raw().child_links.push_back(obj);
  return *this;
}
ObjBuilder& ObjBuilder::lod(u32 obj, float distance) {
  raw().lods.push_back(ObjLod{Float32(distance), obj});
  return *this;
}
ObjBuilder& ObjBuilder::chain_root(u32 chain_root_index) {
  Obj& o = raw();
  if (!o.niff2) o.niff2 = ObjNiff2{};
  o.niff2->chain_root_links.push_back(chain_root_index);
  return *this;
}

ChainRoot& ChainRootBuilder::raw() const {
  return model_->chain_roots().elements[index_];
}
ChainRootBuilder& ChainRootBuilder::anim(u32 group) {
  raw().anim_index = group;
  return *this;
}
ChainRootBuilder& ChainRootBuilder::first_joint(u32 joint) {
  raw().joint_index = joint;
  return *this;
}
ChainRootBuilder& ChainRootBuilder::hang(u32 obj) {
  raw().obj_index.push_back(obj);
  return *this;
}

Joint& JointBuilder::raw() const {
  return model_->joints().elements[index_];
}
JointBuilder& JointBuilder::anim(u32 group) {
  raw().anim_index = group;
  return *this;
}
JointBuilder& JointBuilder::next(u32 joint) {
  raw().joint_index = joint;
  return *this;
}
JointBuilder& JointBuilder::effector(u32 effector_index) {
  raw().effector_index = effector_index;
  return *this;
}
JointBuilder& JointBuilder::down() {
  raw().joint_type |= kJointDown;
  return *this;
}
JointBuilder& JointBuilder::second() {
  raw().joint_type |= kJointSecond;
  return *this;
}
JointBuilder& JointBuilder::resplane(F3 axis) {
  raw().resplane_axis = vec3f(axis);
  return *this;
}
JointBuilder& JointBuilder::hang(u32 obj) {
  raw().obj_index.push_back(obj);
  return *this;
}

Effector& EffectorBuilder::raw() const {
  return model_->effectors().elements[index_];
}
EffectorBuilder& EffectorBuilder::anim(u32 group) {
  raw().anim_index = group;
  return *this;
}
EffectorBuilder& EffectorBuilder::hang(u32 obj) {
  raw().obj_index.push_back(obj);
  return *this;
}

}  // namespace niff2::content
