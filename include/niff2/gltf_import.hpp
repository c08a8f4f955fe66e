// glTF 2.0 → NIFF 2.0: node hierarchy and TRS animation (docs/gltf-import.md).
//
//   niff2::gltf::ImportResult r = niff2::gltf::import_file("walk.glb", {});
//   for (const niff2::gltf::Issue& i : r.report.issues) std::cerr << to_text(i) << '\n';
//   if (r.file) niff2::write_file(*r.file);
//
// Every glTF node becomes an Obj (same index, name kept in the NameList, parent and child links),
// the roots of the chosen glTF scene are the SceneList's obj links, and every Obj has one
// AnimGroup with a Translation, a rotation (OrientationXY, or RotateX/Y/Z in XYZ order) and a
// scale channel (ClassicalScale: glTF's matrix stack W = W_parent·T·R·S is evaluation-rules.md §3's
// classical mode; UniqueScale on request). One glTF animation is imported at `fps` frames per
// second. NIFF keys are integer frames, NIFF has one tangent per key and no slerp, so curves are
// resampled at integer frames where needed and refined until they meet `tolerance`; what is left
// is measured and reported per channel and for the whole hierarchy (world matrices of the
// reference evaluator against a direct glTF evaluation). What NIFF cannot hold (meshes, skins,
// cameras, morph-target weights, other animations, extensions) is reported, never dropped
// silently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "niff2/diagnostic.hpp"
#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)
#include "niff2/file.hpp"

namespace niff2::gltf {

enum class RotationMode {
  kOrientationXY,  // OrientationXY keys: the rotation matrix's X and Y columns
  kEuler,          // RotateX, RotateY, RotateZ keys, anim_rot_mtx_order XYZ (R = Rz·Ry·Rx)
};
enum class ScaleMode {
  kClassical,  // ClassicalScale: exact for glTF's matrix stack (the default)
  kUnique,     // UniqueScale: differs from glTF under non-uniformly scaled parents (reported)
};

struct NIFF2_API ImportOptions {
  double fps = 30;  // frames per glTF second: frame = time · fps
  RotationMode rotation = RotationMode::kOrientationXY;
  ScaleMode scale = ScaleMode::kClassical;
  std::size_t animation = 0;  // which glTF animation to import (when the file has any)
  // Resampling target: largest error a refined segment may keep, in radians for rotations and in
  // units of max(1, largest |component|) of the channel for translation and scale.
  double tolerance = 1e-4;
  // Error measurement: samples per frame (plus every glTF key time and every integer frame).
  int samples_per_frame = 8;
  // World check: at most this many frames (evenly spread over the clip, plus the glTF key times
  // up to as many again), and fewer for big hierarchies (about 4 million node evaluations).
  std::size_t max_world_samples = 4096;
  // Longest clip, in frames: a channel ending later is a frame-range error and keeps its rest
  // value. Import time grows with the frames of each channel; lower it for untrusted files.
  // At most 1e6 (9.25 hours at 30 fps).
  double max_frame = 1e6;
  // Buffer URIs name files relative to the glTF's directory; an absolute path or one that leaves
  // the directory (.., a symbolic link) is an external-path error unless this is set.
  bool allow_external_paths = false;
  // Error bound: when set, the import is made at fps, 2·fps, 3·fps, ... (up to
  // kMaxFpsMultiple·fps) until every channel's max error and the world max error are at most
  // this (radians for rotation channels, units otherwise), refining each channel to a quarter
  // of it (or `tolerance`, whichever is smaller). Keys at a multiple of the source's own rate
  // stay on integer frames, and more frames per glTF segment let refinement follow slerp and
  // curves. The report says which rate was chosen; when none meets the bound, the import with
  // the smallest error is kept and the report has a max-error error.
  std::optional<double> max_error;
  static constexpr unsigned kMaxFpsMultiple = 16;
};

// A finding of the importer is the library's one finding type (diagnostic.hpp): its code says
// what (e.g. "unsupported-mesh", "bad-sampler", "renamed-node"), its path is a glTF JSON path
// (e.g. "nodes[3]", "animations[0].channels[2]"; the input file's path for what concerns the
// whole input), its file and offset are 0. to_text(issue) is "<severity> <code> <path>: <message>".
using Issue = Diagnostic;
using niff2::to_text;  // so that niff2::gltf::to_text(issue) names the same function

// One animated glTF channel (node + path) and the NIFF channel made of it.
struct NIFF2_API ChannelReport {
  u32 node = 0;  // glTF node index = Obj index = AnimGroup index
  std::string node_name;
  std::string path;              // "translation", "rotation", "scale"
  std::string channel;           // NIFF channel: "Translation", "OrientationXY", "RotateX/Y/Z", ...
  std::string interpolation;     // glTF sampler: "STEP", "LINEAR", "CUBICSPLINE"
  std::size_t gltf_channel = 0;  // index in animations[a].channels
  std::size_t source_keys = 0;   // glTF keys
  std::size_t keys = 0;          // NIFF keys written
  std::size_t refined_keys = 0;  // keys added at integer frames to meet the tolerance
  std::size_t rounded_keys = 0;  // glTF key times that were not integer frames
  double max_time_shift = 0;     // largest |round(frame) − frame| of those, in frames
  std::size_t tangent_splits = 0;  // CUBICSPLINE keys whose in- and out-tangent differ
  bool angular = false;            // errors in radians (rotation) rather than units
  double max_error = 0;            // over every sample (sub-frame times included)
  double max_error_frame = 0;      // where
  double max_error_at_frames = 0;  // over integer frames only
};

struct NIFF2_API ImportReport {
  double fps = 30;       // the import rate: base_fps · fps_multiple
  double base_fps = 30;  // ImportOptions::fps
  unsigned fps_multiple = 1;
  std::optional<double> max_error;  // ImportOptions::max_error, when asked for
  bool max_error_met = false;       // with max_error: every error of the report is within it
  std::size_t nodes = 0;
  std::size_t animated_nodes = 0;
  std::optional<std::size_t> animation;  // the glTF animation imported, if the file has one
  std::string animation_name;
  double first_frame = 0, last_frame = 0;  // the NIFF clip range
  std::vector<ChannelReport> channels;     // animated channels, by (node, path)
  std::vector<Issue> issues;
  // World check: largest |entry| difference of a world matrix (3×4 part) between the reference
  // evaluator on the imported file and a direct glTF evaluation (sampler + T·R·S matrix stack).
  double max_world_error = 0;
  double world_error_frame = 0;
  u32 world_error_node = 0;
  std::size_t world_samples = 0;  // frames evaluated

  bool has_errors() const;
};

struct NIFF2_API ImportResult {
  std::optional<File> file;  // nullopt when the input could not be read as glTF at all
  ImportReport report;
};

// From bytes: a .glb (starts with "glTF") or .gltf JSON text. External buffers are looked up in
// base_dir; images are never read.
NIFF2_API ImportResult import_bytes(std::span<const std::uint8_t> bytes,
                                    const std::filesystem::path& base_dir,
                                    const ImportOptions& options = {});
// From bytes alone: the same as import_bytes, except that no file is ever opened. A buffer URI
// other than a data: URI is a gltf-parse error (the input is untrusted, e.g. a fuzzer's).
NIFF2_API ImportResult import_memory(std::span<const std::uint8_t> bytes,
                                     const ImportOptions& options = {});
NIFF2_API ImportResult import_file(const std::filesystem::path& path,
                                   const ImportOptions& options = {});

// The report as text lines (summary, channels, world check, issues).
NIFF2_API std::string to_text(const ImportReport& report);

}  // namespace niff2::gltf
