// A small fluent builder for NIFF models in code: Objs, AnimGroups with channels, constraints and
// NIFF 1.0 records, IK chains (ChainRoot, Joint, Effector), names and external references.
//
//   niff2::content::ModelBuilder b;
//   const u32 parent = b.obj("parent").anim(b.group().unique_scale(2, 1, 1));
//   b.obj("child").parent(parent).anim(b.group().translation(1, 0, 0).rotate_z(kHalfPi));
//   niff2::File file = b.build();
//
// Adding a key sets the channel's bit of use_animation_channel; constraint() sets the slot's bit.
// use_bits() overwrites the word for tests of inconsistent files. Every builder handle converts
// to its element index (u32). Offsets stay 0 (a model built in code was not read from bytes).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "niff2/file.hpp"
#include "niff2/scene.hpp"

namespace niff2::content {

using F3 = std::array<float, 3>;

class ModelBuilder;

class GroupBuilder {
 public:
  GroupBuilder(ModelBuilder& model, u32 index) : model_(&model), index_(index) {}
  u32 index() const { return index_; }
  operator u32() const { return index_; }  // NOLINT: implicit by design
  AnimGroup& raw() const;

  // Channels. The short forms add one CONST key at frame 0.
  GroupBuilder& translation(float x, float y, float z);
  GroupBuilder& translation_key(u32 frame, F3 value, u32 interpolation = interp::kLinear,
                                F3 differential = {});
  GroupBuilder& unique_scale(float x, float y, float z);
  GroupBuilder& unique_scale_key(u32 frame, F3 value, u32 interpolation = interp::kLinear,
                                 F3 differential = {});
  GroupBuilder& classical_scale(float x, float y, float z);
  GroupBuilder& classical_scale_key(u32 frame, F3 value, u32 interpolation = interp::kLinear,
                                    F3 differential = {});
  GroupBuilder& rotate_x(float angle);
  GroupBuilder& rotate_y(float angle);
  GroupBuilder& rotate_z(float angle);
  GroupBuilder& rotate_x_key(u32 frame, float angle, u32 interpolation = interp::kLinear,
                             float differential = 0);
  GroupBuilder& rotate_y_key(u32 frame, float angle, u32 interpolation = interp::kLinear,
                             float differential = 0);
  GroupBuilder& rotate_z_key(u32 frame, float angle, u32 interpolation = interp::kLinear,
                             float differential = 0);
  GroupBuilder& rotate_axis(F3 axis, float angle);
  GroupBuilder& orientation_xy(F3 x_axis, F3 y_axis);
  GroupBuilder& orientation_xy_key(u32 frame, F3 x_axis, F3 y_axis,
                                   u32 interpolation = interp::kLinear);
  GroupBuilder& rot_order(u32 order);

  // Constraints: set the slot's bit and its target.
  GroupBuilder& constraint(Constraint slot, NodeList list, u32 index);
  GroupBuilder& constraint_raw(Constraint slot, u32 kind, u32 index);  // any kind/index words
  // An external target: kind/index 0xffffffff, names added to the ExternalNameList.
  GroupBuilder& external(Constraint slot, std::string_view file_name, std::string_view obj_name);
  GroupBuilder& external_raw(Constraint slot, u32 file_name_index, u32 name_index);
  GroupBuilder& use_bits(u32 use_animation_channel);  // overwrite the whole word

  // NIFF 1.0 records (anim_type is set to match).
  GroupBuilder& niff1_static(F3 translate, F3 rotate = {0, 0, 0}, F3 scale = {1, 1, 1});
  GroupBuilder& niff1_full(F3 translate, F3 rotate = {0, 0, 0}, F3 scale = {1, 1, 1});
  GroupBuilder& niff1_key(u32 frame, F3 translate, F3 rotate = {0, 0, 0}, F3 scale = {1, 1, 1},
                          u32 interpolation = interp1::kLinear);
  GroupBuilder& billboard(u32 lookat_obj, u32 upper_obj);

 private:
  ChannelBlock& channels() const;
  ModelBuilder* model_;
  u32 index_;
};

class ObjBuilder {
 public:
  ObjBuilder(ModelBuilder& model, u32 index) : model_(&model), index_(index) {}
  u32 index() const { return index_; }
  operator u32() const { return index_; }  // NOLINT
  Obj& raw() const;
  ObjBuilder& anim(u32 group);
  ObjBuilder& parent(u32 obj);                   // obj_parent_link
  ObjBuilder& child(u32 obj);                    // appends to obj_child_link[]
  ObjBuilder& lod(u32 obj, float distance = 0);  // appends to obj_lod_link[]
  ObjBuilder& chain_root(u32 chain_root);        // appends to obj_chain_root_link[]

 private:
  ModelBuilder* model_;
  u32 index_;
};

class ChainRootBuilder {
 public:
  ChainRootBuilder(ModelBuilder& model, u32 index) : model_(&model), index_(index) {}
  u32 index() const { return index_; }
  operator u32() const { return index_; }  // NOLINT
  ChainRoot& raw() const;
  ChainRootBuilder& anim(u32 group);
  ChainRootBuilder& first_joint(u32 joint);  // joint_index
  ChainRootBuilder& hang(u32 obj);           // appends to obj_index[]

 private:
  ModelBuilder* model_;
  u32 index_;
};

class JointBuilder {
 public:
  JointBuilder(ModelBuilder& model, u32 index) : model_(&model), index_(index) {}
  u32 index() const { return index_; }
  operator u32() const { return index_; }  // NOLINT
  Joint& raw() const;
  JointBuilder& anim(u32 group);
  JointBuilder& next(u32 joint);         // joint_index
  JointBuilder& effector(u32 effector);  // effector_index
  JointBuilder& down();                  // joint_type |= NIFF2_JOINT_DOWN
  JointBuilder& second();                // joint_type |= NIFF2_2ND_JOINT
  JointBuilder& resplane(F3 axis);
  JointBuilder& hang(u32 obj);

 private:
  ModelBuilder* model_;
  u32 index_;
};

class EffectorBuilder {
 public:
  EffectorBuilder(ModelBuilder& model, u32 index) : model_(&model), index_(index) {}
  u32 index() const { return index_; }
  operator u32() const { return index_; }  // NOLINT
  Effector& raw() const;
  EffectorBuilder& anim(u32 group);
  EffectorBuilder& hang(u32 obj);

 private:
  ModelBuilder* model_;
  u32 index_;
};

class ModelBuilder {
 public:
  ModelBuilder();  // a NIFF 2.0 file with every decoded list present and empty

  ObjBuilder obj(std::string_view name = {});
  ObjBuilder obj_at(u32 index) { return {*this, index}; }
  GroupBuilder group(std::string_view name = {});
  GroupBuilder group_at(u32 index) { return {*this, index}; }
  ChainRootBuilder chain_root(std::string_view name = {});
  ChainRootBuilder chain_root_at(u32 index) { return {*this, index}; }
  JointBuilder joint(float length, std::string_view name = {});
  JointBuilder joint_at(u32 index) { return {*this, index}; }
  EffectorBuilder effector(std::string_view name = {});
  EffectorBuilder effector_at(u32 index) { return {*this, index}; }
  ModelBuilder& scene_chain_root(u32 chain_root);  // scene_chain_root_link_index[]

  u32 name(std::string_view text);           // NameList index (appended)
  u32 external_name(std::string_view text);  // ExternalNameList index (reused when equal)

  File& file() { return file_; }
  File build() const { return file_; }

  ObjList& objs();
  AnimList& anims();
  NameList& names();
  ChainRootList& chain_roots();
  JointList& joints();
  EffectorList& effectors();
  ExternalNameList& external_names();
  SceneList& scene();

 private:
  File file_;
};

}  // namespace niff2::content
