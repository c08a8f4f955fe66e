// The animation checks of the format validator (validator.hpp): AnimGroups, their NIFF 1.0
// records and NIFF 2.0 key arrays, the channel bits and their forbidden combinations
// (niff2-anim-format.md §4 to §7; S§1, S§2, S§8.1 to S§8.7, S§8.25).

#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "format/layout.hpp"
#include "format/validator.hpp"
#include "niff2/validate.hpp"

namespace niff2::format {
namespace {

constexpr std::array<const char*, kChannelCount> kCountField = {
    "rotate_axis_num",    "rotate_x_num",    "rotate_y_num",     "rotate_z_num",
    "orientation_xy_num", "translation_num", "unique_scale_num", "classical_scale_num",
};

const char* record_tag_name(u32 t) {
  switch (t) {
    case tag::kAnimStatic:
      return "TAG_ANIM_STATIC";
    case tag::kAnimFull:
      return "TAG_ANIM_FULL";
    case tag::kAnimKey:
      return "TAG_ANIM_KEY";
    case tag::kAnimBillboardObj:
      return "TAG_ANIM_BILLBOARD_OBJ";
    default:
      return nullptr;
  }
}

std::string beyond_float_message(u32 key) {
  return "key " + decimal(key) +
         " is above 2^24 = 16777216, where a float no longer holds every "
         "integer frame: near it the fast engine's result can differ from the reference "
         "engine's, which is the one to trust";
}

// "NaN", "+inf" or "-inf".
std::string non_finite_name(float value) {
  if (std::isnan(value)) return "NaN";
  return value > 0 ? "+inf" : "-inf";
}

}  // namespace

template <std::size_t N>
void Validator::finite(const std::array<Float32, N>& values, std::size_t offset,
                       const std::string& path, const char* field) {
  for (std::size_t i = 0; i < N; ++i) {
    const float value = values[i];
    if (std::isfinite(value)) continue;
    error("non-finite-value", field_offset(offset, 4 * i), path,
          std::string(field) + "[" + decimal(i) + "] is " + non_finite_name(value) +
              "; the evaluator needs a finite number");
  }
}

// §5.2: translate, rotate, expand_flag, scale.
void Validator::check_values(const AnimTransform& transform, std::size_t offset,
                             const std::string& path) {
  finite(transform.translate, offset, path, "translate");
  finite(transform.rotate, field_offset(offset, 12), path, "rotate");
  finite(transform.scale, field_offset(offset, 28), path, "scale");
}

// §9.4: joint_length at 0x14, resplane_axis at 0x18.
void Validator::check_values(const Joint& joint, const std::string& path) {
  finite(std::array<Float32, 1>{joint.length}, field_offset(joint.offset, 0x14), path,
         "joint_length");
  finite(joint.resplane_axis, field_offset(joint.offset, 0x18), path, "resplane_axis");
}

// ---- AnimGroup (§4, §5, §6, §7) -------------------------------------------------------------
void Validator::check(const AnimGroup& g, std::size_t i, const std::string& list_path) {
  const std::string path = list_path + "/" + indexed("AnimGroup", i);
  const std::size_t off = g.offset;
  element_head(g.tag, tag::kAnimGroup, "TAG_ANIM_GROUP", g.index, i, "this_anim_group_index", off,
               path);
  if (g.header_size != 48)  // S§8.25
    warning("anim-group-header-size", field_offset(off, 8), path,
            "anim_group_header_size is " + decimal(g.header_size) +
                "; the header is 48 bytes and is read as such");
  size_word(g.size_word, element_bytes(g), "anim_group_size", field_offset(off, 0x0c), path);
  name_link(g.name_index, field_offset(off, 0x10), path, "anim_name_index");
  if (!is_rotation_order(g.rot_order))  // S§2
    error("bad-rotation-order", field_offset(off, 0x24), path,
          "anim_rot_mtx_order " + hex_word(g.rot_order) +
              " is not one of the six rotation orders; evaluated as XYZ");
  check_records(g, path);
  const std::size_t neb_at = kAnimGroupHeaderBytes + anim_group_records_bytes(g);
  if (g.channels) check_channels(*g.channels, path);
  extension_block("AnimGroup", g.channels.has_value(), kChannelBlockBytes, g.neb_extra.size(),
                  field_offset(off, 0x28),
                  g.channels ? field_offset(g.channels->offset,
                                            kChannelBlockBytes + key_array_bytes(*g.channels))
                             : field_offset(off, neb_at),
                  path);
  slack(g.tail.size(),
        field_offset(off, neb_at + anim_group_nintendo_block_bytes(g) + g.ueb.size()), path,
        "after the AnimGroup's UserExtensionBlock, inside its size");
}

// S§2.1, S§8.7: every record of every group (anim_num = 0 is never in error).
void Validator::check_records(const AnimGroup& g, const std::string& path) {
  u32 expected = 0;
  const char* type_name = nullptr;
  switch (g.anim_type) {
    case 0:
      expected = tag::kAnimStatic, type_name = "ANIM_TYPE_STATIC";
      break;
    case 2:
      expected = tag::kAnimFull, type_name = "ANIM_TYPE_FULL";
      break;
    case 3:
      expected = tag::kAnimKey, type_name = "ANIM_TYPE_KEY";
      break;
    case 4:
      expected = tag::kAnimBillboardObj, type_name = "ANIM_TYPE_BILLBOARD_OBJ";
      break;
    default:
      break;
  }
  struct KeyRef {
    std::size_t record;
    const AnimKeyBody* body;
  };
  std::vector<KeyRef> keys;
  for (std::size_t j = 0; j < g.records.size(); ++j) {
    const AnimRecord& r = g.records[j];
    const std::string rpath = path + "/" + indexed("Anim", j);
    const char* tname = record_tag_name(r.tag);
    const std::size_t layout = anim_record_layout_bytes(r.tag);
    bool body_ok = false;
    if (r.tag == tag::kAnimStatic || r.tag == tag::kAnimFull)
      body_ok = std::holds_alternative<AnimTransform>(r.body);
    else if (r.tag == tag::kAnimKey)
      body_ok = std::holds_alternative<AnimKeyBody>(r.body);
    else if (r.tag == tag::kAnimBillboardObj)
      body_ok = std::holds_alternative<AnimBillboardBody>(r.body);
    if (!tname) {
      error("bad-anim-record", field_offset(r.offset, 0), rpath,
            "anim_tag " + hex_word(r.tag) + " is not a record tag with a layout" +
                (r.tag == tag::kAnimFrame ? " (TAG_ANIM_FRAME has none)" : ""));
    } else if (!type_name) {
      error("bad-anim-record", field_offset(r.offset, 0), rpath,
            "anim_type " + decimal(g.anim_type) +
                " is not STATIC, FULL, KEY or BILLBOARD_OBJ, so no record matches it");
    } else if (r.tag != expected) {
      error("bad-anim-record", field_offset(r.offset, 0), rpath,
            std::string(tname) + " record in an " + type_name + " group");
    } else if (!body_ok) {
      error("bad-anim-record", field_offset(r.offset, 0), rpath,
            std::holds_alternative<AnimRawBody>(r.body)
                ? "anim_size " + decimal(anim_record_bytes(r)) + " is shorter than the " +
                      decimal(layout) + "-byte " + tname + " layout"
                : std::string("the record's body does not have the ") + tname + " layout");
    }
    if (r.index != j)
      error("index-mismatch", field_offset(r.offset, 4), rpath,
            "this_anim_index is " + decimal(r.index) + " at position " + decimal(j));
    slack(r.tail.size(), field_offset(r.offset, anim_record_body_end(r)), rpath,
          "after the record's layout, inside its anim_size");
    if (const auto* k = std::get_if<AnimKeyBody>(&r.body)) {
      switch (k->interpolation) {
        case interp1::kStatic:
        case interp1::kLinear:
        case interp1::kSlowIn:
        case interp1::kSlowOut:
        case interp1::kSlow:
          break;
        default:  // S§8.2
          error("bad-interpolation", field_offset(r.offset, 0x14), rpath,
                "interpolation_type " + decimal(k->interpolation) +
                    " is not STATIC (0), LINEAR (1), SLOWIN (2), SLOWOUT (4) or SLOW (6)");
      }
      keys.push_back({j, k});
    }
    if (const auto* transform = std::get_if<AnimTransform>(&r.body))
      check_values(*transform, field_offset(r.offset, 12), rpath);
    if (const auto* key_body = std::get_if<AnimKeyBody>(&r.body))
      check_values(key_body->transform, field_offset(r.offset, 24), rpath);
    if (const auto* billboard = std::get_if<AnimBillboardBody>(&r.body))
      check_billboard_targets(*billboard, r.offset, rpath);
  }
  // S§1, S§8.1: KEY records' keys strictly increase; next_key names the following key.
  bool beyond_float_reported = false;
  for (std::size_t n = 0; n < keys.size(); ++n) {
    const AnimRecord& r = g.records[keys[n].record];
    const std::string rpath = path + "/" + indexed("Anim", keys[n].record);
    if (keys[n].body->key > kLargestExactFloatFrame && !beyond_float_reported) {
      beyond_float_reported = true;
      warning("key-beyond-float-precision", field_offset(r.offset, 0x0c), rpath,
              beyond_float_message(keys[n].body->key));
    }
    if (n > 0 && keys[n].body->key <= keys[n - 1].body->key)
      error("keys-not-increasing", field_offset(r.offset, 0x0c), rpath,
            "key " + decimal(keys[n].body->key) + " follows key " + decimal(keys[n - 1].body->key));
    const u32 want = n + 1 < keys.size() ? keys[n + 1].body->key : kNone;
    if (keys[n].body->next_key != want)
      warning("next-key-mismatch", field_offset(r.offset, 0x10), rpath,
              "next_key is " +
                  (keys[n].body->next_key == kNone ? std::string("0xffffffff")
                                                   : decimal(keys[n].body->next_key)) +
                  (n + 1 < keys.size() ? ", the next record's key is " + decimal(want)
                                       : "; the last KEY record holds 0xffffffff"));
  }
}

template <std::size_t N>
void Validator::check_keys(const std::vector<Key<N>>& keys, Channel c, std::size_t array_at,
                           const std::string& path) {
  const std::size_t rs = channel_record_size(c);
  const std::string name(channel_name(c));
  bool beyond_float_reported = false;  // once per key array: the first such key
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::string kpath = path + "/" + indexed(name, k);
    const std::size_t key_at = array_at == 0 ? 0 : array_at + rs * k;
    if (keys[k].interpolation > interp::kHermite)  // S§1, S§8.2: every key, the last too
      error("bad-interpolation", key_at, kpath,
            "interpolation_type " + decimal(keys[k].interpolation) +
                " is not CONST (0), FULL (1), LINEAR (2) or HERMITE (3)");
    finite(keys[k].value, field_offset(key_at, 8), kpath, "value");
    finite(keys[k].differential, field_offset(key_at, 8 + 4 * N), kpath, "differential");
    if (keys[k].key > kLargestExactFloatFrame && !beyond_float_reported) {
      beyond_float_reported = true;
      warning("key-beyond-float-precision", field_offset(key_at, 4), kpath,
              beyond_float_message(keys[k].key));
    }
    if (k > 0 && keys[k].key <= keys[k - 1].key)  // S§1
      error("keys-not-increasing", key_at == 0 ? 0 : key_at + 4, kpath,
            "key " + decimal(keys[k].key) + " follows key " + decimal(keys[k - 1].key));
  }
}

void Validator::check_channels(const ChannelBlock& b, const std::string& path) {
  const u32 use = b.use_animation_channel;
  const std::size_t off = b.offset;
  // S§2: keyed bit ⇔ key count.
  for (int c = 0; c < kChannelCount; ++c) {
    const auto ch = static_cast<Channel>(c);
    const bool bit = (use & channel_bit(ch)) != 0;
    const std::size_t n = b.key_count(ch);
    const std::string cpath = path + "/" + std::string(channel_name(ch));
    if (bit && n == 0)
      error("channel-count-mismatch", field_offset(off, 4 + 4 * std::size_t(c)), cpath,
            "the " + std::string(channel_name(ch)) + " bit is set but " + kCountField[c] +
                " is 0; the channel is absent");
    else if (!bit && n > 0)
      error("channel-count-mismatch", field_offset(off, 4 + 4 * std::size_t(c)), cpath,
            std::string(kCountField[c]) + " is " + decimal(n) + " but the " +
                std::string(channel_name(ch)) + " bit is clear; the channel is absent");
  }
  check_conflicts(use, off, path);
  // Key arrays in §6.5 order.
  std::size_t p = 148;
  auto arr = [&](const auto& keys, Channel c) {
    check_keys(keys, c, field_offset(off, p), path);
    p += keys.size() * channel_record_size(c);
  };
  arr(b.rotate_axis, Channel::kRotateAxis);
  arr(b.rotate_x, Channel::kRotateX);
  arr(b.rotate_y, Channel::kRotateY);
  arr(b.rotate_z, Channel::kRotateZ);
  arr(b.orientation_xy, Channel::kOrientationXY);
  arr(b.translation, Channel::kTranslation);
  arr(b.unique_scale, Channel::kUniqueScale);
  arr(b.classical_scale, Channel::kClassicalScale);
  for (int k = 0; k < kConstraintCount; ++k) check_slot(b, k, path);
}

// §6.2 forbidden combinations, judged on the bits, once per group (S§2, S§8.5). Rotation
// constraints among themselves are rotation-constraint-conflict (the Scene's).
void Validator::check_conflicts(u32 use, std::size_t off, const std::string& path) {
  auto has = [use](int bit) { return (use >> bit & 1u) != 0; };
  auto bit_name = [](int bit) {
    return bit < 8 ? std::string(channel_name(static_cast<Channel>(bit)))
                   : std::string(constraint_name(static_cast<Constraint>(bit - 8)));
  };
  std::vector<std::string> found;
  {
    std::vector<std::string> reps;
    if (has(0)) reps.emplace_back("RotateAxis");
    if (has(1) || has(2) || has(3)) reps.emplace_back("RotateX/Y/Z");
    if (has(4)) reps.emplace_back("OrientationXY");
    if (reps.size() > 1) {
      std::string s = "more than one rotation representation (";
      for (std::size_t k = 0; k < reps.size(); ++k) s += (k ? ", " : "") + reps[k];
      found.push_back(s + ")");
    }
  }
  if (has(6) && has(7)) found.emplace_back("UniqueScale with ClassicalScale");
  struct Rule {
    int constraint;
    u32 excluded;  // bits of use_animation_channel
  };
  static constexpr Rule kRules[] = {
      {8, 0x1d},     // Orientation: RotateAxis, RotateY, RotateZ, OrientationXY
      {9, 0x17},     // Direction: RotateAxis, RotateX, RotateY, OrientationXY
      {10, 0x1b},    // UpVector: RotateAxis, RotateX, RotateZ, OrientationXY
      {11, 0x17},    // PreferredAxis: RotateAxis, RotateX, RotateY, OrientationXY
      {12, 0x20},    // Position: Translation
      {13, 0x40c0},  // UniqueScaleConstraint: UniqueScale, ClassicalScale, CSC
      {14, 0xc0},    // ClassicalScaleConstraint: UniqueScale, ClassicalScale (USC above)
  };
  for (const Rule& rule : kRules) {
    if (!has(rule.constraint)) continue;
    std::string hit;
    for (int e = 0; e < 15; ++e)
      if ((rule.excluded >> e & 1u) != 0 && has(e)) hit += (hit.empty() ? "" : ", ") + bit_name(e);
    if (!hit.empty()) found.push_back(bit_name(rule.constraint) + " excludes " + hit);
  }
  if (found.empty()) return;
  std::string message = "use_animation_channel " + hex_word(use) + ": ";
  for (std::size_t k = 0; k < found.size(); ++k) message += (k ? "; " : "") + found[k];
  error("channel-conflict", field_offset(off, 0), path, message);
}

}  // namespace niff2::format
