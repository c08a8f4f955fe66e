// Tables and small helpers of the file model (file.hpp).

#include <cstdio>

#include "niff2/file.hpp"

namespace niff2 {

const std::array<u32, kListCount> kListTagByHeaderField = {
    tag::kSceneList,        tag::kEnvList,      tag::kCamList,      tag::kLightList,
    tag::kObjList,          tag::kShapeList,    tag::kVtxList,      tag::kColorList,
    tag::kVectorList,       tag::kStList,       tag::kTriList,      tag::kPartList,
    tag::kMatList,          tag::kTexList,      tag::kTexImgList,   tag::kAnimList,
    tag::kCollList,         tag::kSwitchList,   tag::kNameList,     tag::kCiImgList,
    tag::kColorPaletteList, tag::kEnvelopeList, tag::kClusterList,  tag::kWeightList,
    tag::kChainRootList,    tag::kJointList,    tag::kEffectorList, tag::kExternalNameList,
};

const std::array<u32, kListCount> kListTagPhysicalOrder = {
    tag::kSceneList,        tag::kEnvList,      tag::kCamList,      tag::kLightList,
    tag::kObjList,          tag::kShapeList,    tag::kVtxList,      tag::kTriList,
    tag::kColorList,        tag::kVectorList,   tag::kStList,       tag::kPartList,
    tag::kMatList,          tag::kTexList,      tag::kTexImgList,   tag::kAnimList,
    tag::kCollList,         tag::kSwitchList,   tag::kNameList,     tag::kCiImgList,
    tag::kColorPaletteList, tag::kEnvelopeList, tag::kClusterList,  tag::kWeightList,
    tag::kChainRootList,    tag::kJointList,    tag::kEffectorList, tag::kExternalNameList,
};

std::string list_name(u32 list_tag) {
  switch (list_tag) {
    case tag::kSceneList:
      return "SceneList";
    case tag::kEnvList:
      return "EnvList";
    case tag::kCamList:
      return "CamList";
    case tag::kLightList:
      return "LightList";
    case tag::kObjList:
      return "ObjList";
    case tag::kShapeList:
      return "ShapeList";
    case tag::kVtxList:
      return "VtxList";
    case tag::kTriList:
      return "TriList";
    case tag::kColorList:
      return "ColorList";
    case tag::kVectorList:
      return "VectorList";
    case tag::kStList:
      return "StList";
    case tag::kPartList:
      return "PartList";
    case tag::kMatList:
      return "MatList";
    case tag::kTexList:
      return "TexList";
    case tag::kTexImgList:
      return "TexImgList";
    case tag::kAnimList:
      return "AnimList";
    case tag::kCollList:
      return "CollList";
    case tag::kSwitchList:
      return "SwitchList";
    case tag::kNameList:
      return "NameList";
    case tag::kCiImgList:
      return "CiImgList";
    case tag::kColorPaletteList:
      return "ColorPaletteList";
    case tag::kEnvelopeList:
      return "EnvelopeList";
    case tag::kClusterList:
      return "ClusterList";
    case tag::kWeightList:
      return "WeightList";
    case tag::kChainRootList:
      return "ChainRootList";
    case tag::kJointList:
      return "JointList";
    case tag::kEffectorList:
      return "EffectorList";
    case tag::kExternalNameList:
      return "ExternalNameList";
    default:
      break;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "List(0x%08x)", list_tag);
  return buf;
}

int header_field_of_list(u32 list_tag) {
  for (std::size_t i = 0; i < kListTagByHeaderField.size(); ++i)
    if (kListTagByHeaderField[i] == list_tag) return static_cast<int>(i);
  return -1;
}

bool is_known_version(u32 version) {
  const u32 niff_version = version & 0xffffu;
  return niff_version == 0x0100 || niff_version == 0x0200;
}

bool is_rotation_order(u32 word) {
  switch (word) {
    case rot_order::kXYZ:
    case rot_order::kXZY:
    case rot_order::kYXZ:
    case rot_order::kYZX:
    case rot_order::kZXY:
    case rot_order::kZYX:
      return true;
    default:
      return false;
  }
}

std::string_view channel_name(Channel c) {
  static constexpr std::string_view kNames[kChannelCount] = {
      "RotateAxis",    "RotateX",     "RotateY",     "RotateZ",
      "OrientationXY", "Translation", "UniqueScale", "ClassicalScale"};
  return kNames[static_cast<int>(c)];
}

std::optional<Channel> channel_from_name(std::string_view name) {
  for (int c = 0; c < kChannelCount; ++c)
    if (channel_name(static_cast<Channel>(c)) == name) return static_cast<Channel>(c);
  return std::nullopt;
}

std::size_t channel_record_size(Channel c) {
  static constexpr std::size_t kSizes[kChannelCount] = {40, 16, 16, 16, 56, 32, 32, 32};
  return kSizes[static_cast<int>(c)];
}

std::string_view constraint_name(Constraint c) {
  static constexpr std::string_view kNames[kConstraintCount] = {
      "OrientationConstraint",   "DirectionConstraint", "UpVectorConstraint",
      "PreferredAxisConstraint", "PositionConstraint",  "UniqueScaleConstraint",
      "ClassicalScaleConstraint"};
  return kNames[static_cast<int>(c)];
}

std::size_t ChannelBlock::key_count(Channel c) const {
  switch (c) {
    case Channel::kRotateAxis:
      return rotate_axis.size();
    case Channel::kRotateX:
      return rotate_x.size();
    case Channel::kRotateY:
      return rotate_y.size();
    case Channel::kRotateZ:
      return rotate_z.size();
    case Channel::kOrientationXY:
      return orientation_xy.size();
    case Channel::kTranslation:
      return translation.size();
    case Channel::kUniqueScale:
      return unique_scale.size();
    case Channel::kClassicalScale:
      return classical_scale.size();
  }
  return 0;
}

std::string Name::str() const {
  std::string s;
  for (std::uint8_t b : text) {
    if (b == 0) break;
    s.push_back(static_cast<char>(b));
  }
  return s;
}

void Name::set(std::string_view s) {
  text.assign(s.begin(), s.end());
  do text.push_back(0);
  while (text.size() % 4 != 0);
}

u32 list_tag(const List& list) {
  struct Visitor {
    u32 operator()(const OpaqueList& l) const { return l.tag; }
    u32 operator()(const SceneList&) const { return tag::kSceneList; }
    u32 operator()(const ObjList&) const { return tag::kObjList; }
    u32 operator()(const AnimList&) const { return tag::kAnimList; }
    u32 operator()(const NameList&) const { return tag::kNameList; }
    u32 operator()(const ChainRootList&) const { return tag::kChainRootList; }
    u32 operator()(const JointList&) const { return tag::kJointList; }
    u32 operator()(const EffectorList&) const { return tag::kEffectorList; }
    u32 operator()(const ExternalNameList&) const { return tag::kExternalNameList; }
  };
  return std::visit(Visitor{}, list);
}

}  // namespace niff2
