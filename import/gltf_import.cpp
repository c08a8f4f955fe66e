// glTF → NIFF 2.0 (include/niff2/gltf_import.hpp, docs/gltf-import.md): builds the File from the
// SourceModel, resamples every animated channel, validates the result and measures it against a
// direct evaluation of the glTF animation.
#include "niff2/gltf_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

#include "import/gltf_curves.hpp"
#include "import/gltf_resample.hpp"
#include "import/gltf_source.hpp"
#include "niff2/io.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"

namespace niff2::gltf {

bool ImportReport::has_errors() const {
  return std::any_of(issues.begin(), issues.end(),
                     [](const Issue& i) { return i.severity == Diagnostic::Severity::kError; });
}

namespace {

using namespace detail;
using Severity = Diagnostic::Severity;

// The importer handles channels up to this frame (keys are u32; error scans and the Euler track
// are linear in the length).
constexpr double kMaxFrame = 1e6;  // 9.25 hours at 30 fps: ImportOptions::max_frame's bound

// ---- an empty NIFF 2.0 file ----------------------------------------------------------------

Bytes be_words(std::initializer_list<u32> words) {
  Bytes b;
  for (u32 w : words)
    for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<std::uint8_t>(w >> s));
  return b;
}

// Every list of §2.2 in physical order, empty (24-byte headers; ColorList / VectorList 28,
// SEMANTICS §8.24), with a NIFF 2.0 FileHeader and SceneList block.
File empty_niff2() {
  File f;
  f.header.version = 0x02000200;  // maker 0x02, tool 0x00, NIFF 2.00
  f.header.niff2_list_num_byte.emplace();
  for (u32 t : kListTagPhysicalOrder) {
    switch (t) {
      case tag::kSceneList: {
        SceneList s;
        s.niff2 = SceneNiff2{};
        f.lists.emplace_back(std::move(s));
        break;
      }
      case tag::kObjList:
        f.lists.emplace_back(ObjList{});
        break;
      case tag::kAnimList:
        f.lists.emplace_back(AnimList{});
        break;
      case tag::kNameList:
        f.lists.emplace_back(NameList{});
        break;
      case tag::kChainRootList:
        f.lists.emplace_back(ChainRootList{});
        break;
      case tag::kJointList:
        f.lists.emplace_back(JointList{});
        break;
      case tag::kEffectorList:
        f.lists.emplace_back(EffectorList{});
        break;
      case tag::kExternalNameList:
        f.lists.emplace_back(ExternalNameList{});
        break;
      case tag::kColorList:
      case tag::kVectorList:
        f.lists.emplace_back(OpaqueList{t, be_words({t, 28, 28, 0, 0, 0, 0}), 0});
        break;
      default:
        f.lists.emplace_back(OpaqueList{t, be_words({t, 24, 24, 0, 0, 0}), 0});
        break;
    }
  }
  return f;
}

// A NIFF name: characters 0x21..0x7e only (§10); others become '_'.
std::string niff_name(const std::string& s, const std::string& fallback) {
  if (s.empty()) return fallback;
  std::string out = s;
  for (char& ch : out)
    if (static_cast<unsigned char>(ch) < 0x21 || static_cast<unsigned char>(ch) > 0x7e) ch = '_';
  return out;
}

u32 add_name(NameList& names, const std::string& s) {
  Name n;
  n.set(s);
  names.elements.push_back(std::move(n));
  return static_cast<u32>(names.elements.size() - 1);
}

const char* path_name(Path p) {
  switch (p) {
    case Path::kTranslation:
      return "translation";
    case Path::kRotation:
      return "rotation";
    case Path::kScale:
      return "scale";
  }
  return "?";
}

// A frame number: integers in full ("3000000", not "3e+06"), others to 3 decimals.
std::string frame_text(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string channel_path(std::size_t animation, std::size_t channel) {
  return "animations[" + std::to_string(animation) + "].channels[" + std::to_string(channel) + "]";
}

std::string node_text(std::size_t node, const std::string& name) {
  return "nodes[" + std::to_string(node) + "]" + (name.empty() ? "" : " \"" + name + "\"");
}

// Whether every key value and differential is a finite float (a glTF curve may reach values
// beyond float32's range, which a NIFF key would hold as infinity).
bool keys_are_finite(const Resampled& r) {
  auto finite = [](const auto& keys) {
    for (const auto& k : keys)
      for (std::size_t c = 0; c < k.value.size(); ++c)
        if (!std::isfinite(static_cast<float>(k.value[c])) ||
            !std::isfinite(static_cast<float>(k.differential[c])))
          return false;
    return true;
  };
  return finite(r.vec3) && finite(r.orientation) && finite(r.euler[0]) && finite(r.euler[1]) &&
         finite(r.euler[2]);
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// ---- the direct glTF evaluation (world check) --------------------------------------------

using Mat4 = std::array<double, 16>;  // column-major

Mat4 trs(const Vec3& t, const Quat& q, const Vec3& s) {
  const Mat3 r = quat_to_matrix(q);
  Mat4 m{};
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[c * 4 + row] = r(row, c) * s[static_cast<std::size_t>(c)];
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  m[15] = 1;
  return m;
}

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 m{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
      m[c * 4 + r] = s;
    }
  return m;
}

struct NodeCurves {
  const FrameCurve* path[3] = {nullptr, nullptr, nullptr};
};

// World matrices of every node at frame t, parents first (`order`).
std::vector<Mat4> gltf_world(const SourceModel& src, const std::vector<NodeCurves>& curves,
                             const std::vector<std::size_t>& order, double t) {
  std::vector<Mat4> world(src.nodes.size());
  for (std::size_t i : order) {
    const SourceNode& n = src.nodes[i];
    Vec3 tr = n.translation, sc = n.scale;
    Quat q = n.rotation;
    if (const FrameCurve* c = curves[i].path[0]) c->value(t, tr.data());
    if (const FrameCurve* c = curves[i].path[1]) c->value(t, q.data());
    if (const FrameCurve* c = curves[i].path[2]) c->value(t, sc.data());
    const Mat4 local = trs(tr, q, sc);
    world[i] = n.parent < 0 ? local : mul(world[static_cast<std::size_t>(n.parent)], local);
  }
  return world;
}

void world_check(const File& file, const SourceModel& src, const std::vector<NodeCurves>& curves,
                 const ImportOptions& options, ImportReport& report) {
  const Scene scene(file, "import.niff");
  std::vector<std::size_t> order;  // parents first
  std::vector<std::size_t> stack;
  for (std::size_t i = src.nodes.size(); i-- > 0;)
    if (src.nodes[i].parent < 0) stack.push_back(i);
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    stack.pop_back();
    order.push_back(i);
    const auto& ch = src.nodes[i].children;
    for (auto it = ch.rbegin(); it != ch.rend(); ++it)
      stack.push_back(static_cast<std::size_t>(*it));
  }
  std::vector<NodeId> ids(src.nodes.size(), kNoNode);
  for (std::size_t i = 0; i < src.nodes.size(); ++i)
    ids[i] = scene.find({0, NodeList::kObj, static_cast<u32>(i)});

  const double lo = report.first_frame, hi = report.last_frame;
  const double per_frame = 4;
  const auto wanted = static_cast<std::size_t>(std::ceil((hi - lo) * per_frame)) + 1;
  // At most max_world_samples frames, and about 4 million node evaluations in all.
  const std::size_t budget =
      std::max<std::size_t>(16, 4'000'000 / std::max<std::size_t>(1, src.nodes.size()));
  const std::size_t cap = std::min(options.max_world_samples, budget);
  const std::size_t n = std::max<std::size_t>(1, std::min(wanted, cap));
  std::vector<double> frames;  // an even grid, plus every glTF key time
  for (std::size_t s = 0; s < n; ++s)
    frames.push_back(n == 1 ? lo
                            : lo + (hi - lo) * static_cast<double>(s) / static_cast<double>(n - 1));
  for (const auto& nc : curves)
    for (const FrameCurve* c : nc.path)
      if (c)
        for (double t : c->times())
          if (frames.size() < 2 * cap) frames.push_back(t);
  for (const double t : frames) {
    const auto pose = reference::evaluate(scene, t);
    const auto world = gltf_world(src, curves, order, t);
    for (std::size_t i = 0; i < src.nodes.size(); ++i) {
      if (ids[i] == kNoNode) continue;
      const auto& w = pose[ids[i]].world;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r) {
          const auto k = static_cast<std::size_t>(c * 4 + r);
          // A matrix that is not finite cannot be compared: its error is infinite.
          const double e = std::isfinite(w[k]) && std::isfinite(world[i][k])
                               ? std::abs(w[k] - world[i][k])
                               : std::numeric_limits<double>::infinity();
          if (e > report.max_world_error) {
            report.max_world_error = e;
            report.world_error_frame = t;
            report.world_error_node = static_cast<u32>(i);
          }
        }
    }
  }
  report.world_samples = frames.size();
}

// An error that is not finite measures nothing: the import is not usable as it stands.
void report_non_finite_errors(ImportReport& report) {
  for (const ChannelReport& c : report.channels)
    if (!std::isfinite(c.max_error))
      report.issues.push_back(make_issue(
          Severity::kError, "non-finite-error",
          channel_path(report.animation.value_or(0), c.gltf_channel),
          "the error of the " + c.path + " of " + node_text(c.node, c.node_name) + " is " +
              fmt(c.max_error) + " (at frame " + frame_text(c.max_error_frame) + ")"));
  if (!std::isfinite(report.max_world_error))
    report.issues.push_back(
        make_issue(Severity::kError, "non-finite-error",
                   "nodes[" + std::to_string(report.world_error_node) + "]",
                   "the world check's error is " + fmt(report.max_world_error) + " at frame " +
                       frame_text(report.world_error_frame) +
                       ": a world matrix is not finite (the scales of the hierarchy overflow)"));
}

void check_output(const File& file, ImportReport& report) {
  auto add = [&report](const Diagnostic& d) {
    const bool error = d.severity == Diagnostic::Severity::kError;
    report.issues.push_back(make_issue(error ? Severity::kError : Severity::kWarning,
                                       error ? "invalid-output" : "output-warning", d.path,
                                       d.code + ": " + d.message));
  };
  for (const Diagnostic& d : validate_file(file)) add(d);
  const Scene scene(file, "import.niff");
  for (const Diagnostic& d : scene.diagnostics()) add(d);
}

// One import at options.fps; refinement also aims at `absolute_tolerance` (units or radians).
ImportResult import_at_rate(std::span<const std::uint8_t> bytes,
                            const std::optional<std::filesystem::path>& base_dir,
                            const ImportOptions& options, double absolute_tolerance) {
  ImportResult result;
  ImportReport& report = result.report;
  report.fps = options.fps;
  report.base_fps = options.fps;
  if (!(options.fps > 0) || !std::isfinite(options.fps) || options.fps > 1e6) {
    report.issues.push_back(
        make_issue(Severity::kError, "bad-option", "", "fps must be in (0, 1e6]"));
    return result;
  }
  if (!(options.tolerance > 0) || !std::isfinite(options.tolerance)) {
    report.issues.push_back(
        make_issue(Severity::kError, "bad-option", "", "tolerance must be positive"));
    return result;
  }
  if (!(options.max_frame >= 0) || options.max_frame > kMaxFrame) {
    report.issues.push_back(
        make_issue(Severity::kError, "bad-option", "", "max_frame must be in [0, 1e6]"));
    return result;
  }
  const SourceModel src = load_source(bytes, base_dir, options, report.issues);
  if (!src.ok) return result;
  report.nodes = src.nodes.size();
  report.animation = src.animation;
  report.animation_name = src.animation_name;

  File file = empty_niff2();
  auto& scene = *file.find<SceneList>();
  auto& objs = *file.find<ObjList>();
  auto& anims = *file.find<AnimList>();
  auto& names = *file.find<NameList>();
  scene.name_index = add_name(names, niff_name(src.scene_name, "scene"));
  for (int r : src.scene_roots) scene.obj_links.push_back(static_cast<u32>(r));

  // Frame curves of the usable channels, per node and path.
  std::vector<FrameCurve> frame_curves;
  frame_curves.reserve(src.channels.size());
  std::vector<const SourceChannel*> channel_of;
  for (const SourceChannel& ch : src.channels) {
    // The last value is held from the integer frame at or after the last key on (times within
    // 1e-4 frames of an integer frame are on it, as in FrameCurve).
    const double last = std::ceil(ch.curve.times.back() * options.fps - 1e-4);
    if (last > options.max_frame) {
      report.issues.push_back(
          make_issue(Severity::kError, "frame-range", channel_path(*src.animation, ch.gltf_channel),
                     "the channel ends at frame " + frame_text(last) +
                         "; the import handles up to frame " + frame_text(options.max_frame) +
                         " (a lower fps or a higher max_frame); it keeps its rest value"));
      continue;
    }
    frame_curves.emplace_back(ch.curve, options.fps);
    channel_of.push_back(&ch);
  }
  std::vector<NodeCurves> curves(src.nodes.size());
  std::vector<std::size_t> curve_channel(frame_curves.size());
  for (std::size_t k = 0; k < frame_curves.size(); ++k)
    curves[static_cast<std::size_t>(channel_of[k]->node)]
        .path[static_cast<std::size_t>(channel_of[k]->path)] = &frame_curves[k];

  const bool euler = options.rotation == RotationMode::kEuler;
  const bool unique = options.scale == ScaleMode::kUnique;
  bool unique_mismatch = false;
  double last_frame = 0;
  for (std::size_t i = 0; i < src.nodes.size(); ++i) {
    const SourceNode& node = src.nodes[i];
    const std::string name = niff_name(node.name, "node" + std::to_string(i));
    if (name != node.name && !node.name.empty())
      report.issues.push_back(make_issue(Severity::kInfo, "renamed-node",
                                         "nodes[" + std::to_string(i) + "]",
                                         "name \"" + node.name +
                                             "\" holds characters a NIFF name cannot "
                                             "(0x21..0x7e only); stored as \"" +
                                             name + "\""));
    Obj o;
    o.name_index = add_name(names, name);
    o.anim_link = static_cast<u32>(i);
    o.parent_link = node.parent < 0 ? kNone : static_cast<u32>(node.parent);
    for (int c : node.children) o.child_links.push_back(static_cast<u32>(c));
    o.niff2 = ObjNiff2{};
    objs.elements.push_back(std::move(o));

    AnimGroup g;
    g.name_index = add_name(names, name + "_anim");
    ChannelBlock b;
    bool animated = false;
    for (int p = 0; p < 3; ++p) {
      const FrameCurve* c = curves[i].path[p];
      const auto path = static_cast<Path>(p);
      const bool rotation = path == Path::kRotation;
      const Target target = !rotation ? Target::kVec3
                            : euler   ? Target::kEuler
                                      : Target::kOrientationXY;
      std::optional<Resampled> resampled;
      const SourceChannel* sc = nullptr;
      if (c) {
        for (std::size_t k = 0; k < frame_curves.size(); ++k)
          if (&frame_curves[k] == c) sc = channel_of[k];
        resampled = resample(*c, target, std::min(options.tolerance, absolute_tolerance),
                             options.samples_per_frame, absolute_tolerance);
        if (!keys_are_finite(*resampled)) {
          report.issues.push_back(make_issue(
              Severity::kError, "value-range", channel_path(*src.animation, sc->gltf_channel),
              std::string("the ") + path_name(path) + " of " + node_text(i, node.name) +
                  " reaches values a NIFF key (float32) cannot hold; it keeps its rest value"));
          curves[i].path[p] = nullptr;
          c = nullptr;
        }
      }
      if (!c) {  // rest value: one CONST key at frame 0
        if (path == Path::kTranslation) {
          b.translation = {constant_vec3(node.translation)};
        } else if (rotation) {
          const Mat3 r = quat_to_matrix(node.rotation);
          if (euler) {
            const auto e = constant_euler(r);
            b.rotate_x = {e[0]};
            b.rotate_y = {e[1]};
            b.rotate_z = {e[2]};
          } else {
            b.orientation_xy = {constant_orientation(r)};
          }
        } else {
          // (An if, not `(unique ? a : b) = {...}`: GCC 12.2 -O3 miscompiles that form here,
          // passing an unset address to constant_vec3.)
          std::vector<Vec3Key>& scale_keys = unique ? b.unique_scale : b.classical_scale;
          scale_keys.clear();
          scale_keys.push_back(constant_vec3(node.scale));
        }
        continue;
      }
      animated = true;
      Resampled& r = *resampled;
      if (path == Path::kTranslation) {
        b.translation = std::move(r.vec3);
        r.report.channel = "Translation";
      } else if (rotation) {
        if (euler) {
          b.rotate_x = std::move(r.euler[0]);
          b.rotate_y = std::move(r.euler[1]);
          b.rotate_z = std::move(r.euler[2]);
        } else {
          b.orientation_xy = std::move(r.orientation);
        }
      } else {
        if (unique) {
          b.unique_scale = std::move(r.vec3);
        } else {
          b.classical_scale = std::move(r.vec3);
        }
        r.report.channel = unique ? "UniqueScale" : "ClassicalScale";
      }
      r.report.node = static_cast<u32>(i);
      r.report.node_name = node.name;
      r.report.path = path_name(path);
      r.report.gltf_channel = sc ? sc->gltf_channel : 0;
      report.channels.push_back(std::move(r.report));
    }
    report.animated_nodes += animated ? 1 : 0;
    for (int ch = 0; ch < kChannelCount; ++ch) {
      const auto channel = static_cast<Channel>(ch);
      if (b.key_count(channel) > 0) b.use_animation_channel |= channel_bit(channel);
    }
    auto bump = [&last_frame](const auto& keys) {
      for (const auto& k : keys) last_frame = std::max(last_frame, static_cast<double>(k.key));
    };
    bump(b.translation);
    bump(b.orientation_xy);
    bump(b.rotate_x);
    bump(b.classical_scale);
    bump(b.unique_scale);
    g.channels = std::move(b);
    anims.elements.push_back(std::move(g));

    // Unique scale differs from glTF's matrix stack under a non-uniform scale with children.
    if (unique && !node.children.empty()) {
      const bool scale_animated = curves[i].path[2] != nullptr;
      const auto& s = node.scale;
      if (scale_animated || std::abs(s[0] - s[1]) > 1e-9 || std::abs(s[1] - s[2]) > 1e-9)
        unique_mismatch = true;
    }
  }
  if (unique_mismatch)
    report.issues.push_back(make_issue(
        Severity::kWarning, "unique-scale", "",
        "--scale unique: a scaled node has children; SOFTIMAGE unique scale does not shear them "
        "as glTF's matrix stack does (see the world error)"));
  finalize_sizes(file);
  report.first_frame = 0;
  report.last_frame = last_frame;
  check_output(file, report);
  world_check(file, src, curves, options, report);
  report_non_finite_errors(report);
  result.file = std::move(file);
  return result;
}

// The largest error the report states: every channel's and the world check's.
double largest_error(const ImportReport& report) {
  double e = report.max_world_error;
  for (const ChannelReport& c : report.channels) e = std::max(e, c.max_error);
  return e;
}

std::size_t count_code(const ImportReport& report, std::string_view code) {
  return static_cast<std::size_t>(std::count_if(report.issues.begin(), report.issues.end(),
                                                [code](const Issue& i) { return i.code == code; }));
}

// import_bytes with base_dir, import_memory without (no file system access). With max_error,
// the import is repeated at multiples of the asked fps until its errors are within the bound.
ImportResult import_source(std::span<const std::uint8_t> bytes,
                           const std::optional<std::filesystem::path>& base_dir,
                           const ImportOptions& options) {
  constexpr double kAny = std::numeric_limits<double>::infinity();
  if (!options.max_error) return import_at_rate(bytes, base_dir, options, kAny);
  const double bound = *options.max_error;
  if (!(bound > 0) || !std::isfinite(bound)) {
    ImportResult r;
    r.report.fps = r.report.base_fps = options.fps;
    r.report.issues.push_back(
        make_issue(Severity::kError, "bad-option", "", "max_error must be positive and finite"));
    return r;
  }
  // A quarter of the bound for each channel's refinement: the refinement judges its samples,
  // the bound is on the polished maximum and on world matrices, where errors of a hierarchy add.
  const double target = bound / 4;
  ImportOptions o = options;
  std::optional<ImportResult> best;
  double best_error = kAny;
  unsigned best_multiple = 1;
  std::size_t first_range_errors = 0;
  for (unsigned k = 1; k <= ImportOptions::kMaxFpsMultiple && options.fps * k <= 1e6; ++k) {
    o.fps = options.fps * k;
    ImportResult r = import_at_rate(bytes, base_dir, o, target);
    if (!r.file) return r;  // not imported at all: no rate changes that
    const std::size_t range_errors = count_code(r.report, "frame-range");
    if (k == 1) first_range_errors = range_errors;
    if (range_errors > first_range_errors) break;  // higher rates only cut more channels
    const double e = largest_error(r.report);
    if (!best || e < best_error) {
      best = std::move(r);
      best_error = e;
      best_multiple = k;
    }
    if (best_error <= bound || !std::isfinite(e)) break;  // met, or no rate helps an overflow
  }
  if (!best) return import_at_rate(bytes, base_dir, options, target);  // fps out of range
  ImportReport& report = best->report;
  report.base_fps = options.fps;
  report.fps_multiple = best_multiple;
  report.max_error = bound;
  report.max_error_met = best_error <= bound;
  if (!report.max_error_met)
    report.issues.push_back(make_issue(
        Severity::kError, "max-error", "",
        "no import rate from " + fmt(options.fps) + " to " + fmt(o.fps) + " fps (multiples of " +
            fmt(options.fps) + ") meets max error " + fmt(bound) + "; the smallest error is " +
            fmt(best_error) + ", at " + fmt(report.fps) + " fps, which is written"));
  return std::move(*best);
}

}  // namespace

ImportResult import_bytes(std::span<const std::uint8_t> bytes,
                          const std::filesystem::path& base_dir, const ImportOptions& options) {
  return import_source(bytes, base_dir, options);
}

ImportResult import_memory(std::span<const std::uint8_t> bytes, const ImportOptions& options) {
  return import_source(bytes, std::nullopt, options);
}

ImportResult import_file(const std::filesystem::path& path, const ImportOptions& options) {
  const auto bytes = read_bytes(path);  // the NIFF reader's size limit, checked before reading
  if (!bytes) {
    ImportResult r;
    r.report.fps = options.fps;
    r.report.issues.push_back(
        make_issue(Severity::kError, bytes.error().code, path.string(), bytes.error().message));
    return r;
  }
  ImportResult r = import_bytes(*bytes, path.parent_path(), options);
  // What concerns the whole input (a parse error, a version) is about this file; a bad option
  // is not.
  for (Issue& i : r.report.issues)
    if (i.path.empty() && i.code != "bad-option") i.path = path.string();
  return r;
}

std::string to_text(const ImportReport& r) {
  std::ostringstream s;
  if (r.world_samples == 0) {  // nothing was imported: the issues say why
    for (const Issue& i : r.issues) s << to_text(i) << '\n';
    return s.str();
  }
  s << "nodes " << r.nodes << " (" << r.animated_nodes << " animated)";
  if (r.animation)
    s << ", animation " << *r.animation
      << (r.animation_name.empty() ? "" : " \"" + r.animation_name + "\"");
  s << ", " << r.fps << " fps, frames " << frame_text(r.first_frame) << ".."
    << frame_text(r.last_frame) << '\n';
  for (const ChannelReport& c : r.channels) {
    const char* unit = c.angular ? " rad" : "";
    s << "channel nodes[" << c.node << "]"
      << (c.node_name.empty() ? "" : " \"" + c.node_name + "\"") << ' ' << c.path << ": "
      << c.interpolation << ' ' << c.source_keys << " keys -> " << c.channel << ' ' << c.keys
      << " keys";
    if (c.refined_keys) s << " (" << c.refined_keys << " added by refinement)";
    s << "; max error " << fmt(c.max_error) << unit << " at frame " << frame_text(c.max_error_frame)
      << ", " << fmt(c.max_error_at_frames) << unit << " at integer frames\n";
    if (c.rounded_keys)
      s << "  " << c.rounded_keys << " key time(s) off integer frames (max shift "
        << fmt(c.max_time_shift) << " frames): "
        << (c.interpolation == "STEP" ? "steps moved to the next frame"
                                      : "resampled at integer frames")
        << '\n';
    if (c.tangent_splits)
      s << "  " << c.tangent_splits
        << " key(s) with different in- and out-tangents: each keeps its out-tangent, the segment "
           "before it is refined\n";
  }
  if (r.world_samples)
    s << "world max error " << fmt(r.max_world_error) << " (nodes[" << r.world_error_node
      << "], frame " << frame_text(r.world_error_frame) << ") over " << r.world_samples
      << " frames\n";
  if (r.max_error && r.max_error_met)
    s << "max error " << fmt(*r.max_error) << " met at " << fmt(r.fps) << " fps (" << r.fps_multiple
      << " x " << fmt(r.base_fps) << " fps)\n";
  for (const Issue& i : r.issues) s << to_text(i) << '\n';
  return s.str();
}

}  // namespace niff2::gltf
