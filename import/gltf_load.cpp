// glTF → SourceModel: parse with tinygltf, check the hierarchy, decode the animation accessors,
// and report everything the importer does not carry over. The only TU (with tinygltf_impl.cpp)
// that sees tinygltf types.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "import/gltf_source.hpp"
#include "import/tinygltf_config.hpp"

namespace niff2::gltf::detail {
namespace {

using Severity = Diagnostic::Severity;

class Reporter {
 public:
  explicit Reporter(std::vector<Issue>& issues) : issues_(issues) {}
  void operator()(Severity s, std::string code, std::string path, std::string message) {
    issues_.push_back(make_issue(s, std::move(code), std::move(path), std::move(message)));
  }

 private:
  std::vector<Issue>& issues_;
};

std::string at(std::string_view array, std::size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

std::string name_part(const std::string& name) {
  return name.empty() ? "" : " \"" + name + "\"";
}

// Embedded image bytes are accepted and ignored (tinygltf_config.hpp).
bool ignore_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                  const unsigned char*, int, void*) {
  return true;
}

// File system callbacks for import_memory: nothing exists and nothing is read or written.
bool no_file_exists(const std::string&, void*) {
  return false;
}
std::string keep_file_path(const std::string& path, void*) {
  return path;
}
bool no_file_read(std::vector<unsigned char>*, std::string* err, const std::string& path, void*) {
  if (err) *err += "external file \"" + path + "\" not read (import from memory)\n";
  return false;
}
bool no_file_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "no file is written (import from memory)\n";
  return false;
}

// File system callbacks for import_bytes / import_file: buffer URIs are resolved against the
// glTF's directory (glTF 2.0 §3.3: relative URIs are relative to the glTF file). An absolute
// path, a ".." escape, a symbolic link leading out of the directory and any URI scheme other
// than data: are refused from the URI alone, before any file outside is looked at, so the error
// tells nothing about such files; `allow_outside` (ImportOptions::allow_external_paths) lets
// paths (not schemes) out. tinygltf joins each URI to the base directory it is given and also
// tries the current directory: it is given kDirTag as its base, and a path without the tag (the
// current-directory try) is never opened.
constexpr std::string_view kDirTag = "<gltf-dir>";
constexpr std::uintmax_t kMaxBufferFile = std::uintmax_t{1} << 30;

struct BufferFiles {
  std::filesystem::path dir;  // the glTF's directory ("" is the current one)
  bool allow_outside = false;
  std::vector<std::string> refused_uris, refusals;  // each refused URI and why
};

// The file a decoded buffer URI names, or nullopt with the reason in `why`.
std::optional<std::filesystem::path> resolve_buffer_uri(const BufferFiles& files,
                                                        const std::string& uri, std::string& why) {
  namespace fs = std::filesystem;
  const std::string quoted = "buffer URI \"" + uri + "\"";
  const std::size_t colon = uri.find(':');
  if (colon != std::string::npos && colon > 0 && uri.find('/') > colon &&
      std::all_of(uri.begin(), uri.begin() + static_cast<std::ptrdiff_t>(colon), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '+' || ch == '-' || ch == '.';
      })) {
    why = quoted + " has a scheme (" + uri.substr(0, colon) +
          ":); only data: URIs and file paths relative to the glTF are read";
    return std::nullopt;
  }
  if (uri.find('\0') != std::string::npos) {
    why = quoted + " holds a NUL character";
    return std::nullopt;
  }
  const fs::path path(uri);
  const fs::path dir = files.dir.empty() ? fs::path(".") : files.dir;
  if (path.is_absolute()) {
    if (files.allow_outside) return path;
    why = quoted +
          " is an absolute path; buffers are read from the glTF's directory only "
          "(--allow-external-paths reads it)";
    return std::nullopt;
  }
  const fs::path normal = path.lexically_normal();
  if (!files.allow_outside && !normal.empty() && *normal.begin() == "..") {
    why = quoted +
          " leaves the glTF's directory; buffers are read from that directory only "
          "(--allow-external-paths reads it)";
    return std::nullopt;
  }
  const fs::path joined = dir / normal;
  if (files.allow_outside) return joined;
  // A symbolic link inside the directory may still lead out of it.
  std::error_code ec_dir, ec_file;
  const fs::path real_dir = fs::weakly_canonical(dir, ec_dir);
  const fs::path real_file = fs::weakly_canonical(joined, ec_file);
  const fs::path inside = real_file.lexically_relative(real_dir);
  if (ec_dir || ec_file || inside.empty() || *inside.begin() == "..") {
    why = quoted +
          " resolves outside the glTF's directory (through a symbolic link); buffers are read "
          "from that directory only (--allow-external-paths reads it)";
    return std::nullopt;
  }
  return joined;
}

std::string buffer_file_path(const std::string& tagged, void* user_data) {
  auto& files = *static_cast<BufferFiles*>(user_data);
  const std::string prefix = std::string(kDirTag) + "/";
  if (tagged.compare(0, prefix.size(), prefix) != 0) return {};  // tinygltf's "." try
  const std::string uri = tagged.substr(prefix.size());
  std::string why;
  const auto path = resolve_buffer_uri(files, uri, why);
  if (!path) {
    files.refused_uris.push_back(uri);
    files.refusals.push_back(why);
    return {};
  }
  return path->string();
}
bool buffer_file_exists(const std::string& path, void*) {
  std::error_code ec;
  return !path.empty() && std::filesystem::is_regular_file(path, ec);
}
bool read_buffer_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                      void*) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size > kMaxBufferFile) {
    if (err)
      *err += ec ? "cannot read the buffer file\n" : "the buffer file is larger than 1 GiB\n";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  out->resize(static_cast<std::size_t>(size));
  if (!in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size))) {
    if (err) *err += "cannot read the buffer file\n";
    return false;
  }
  return true;
}

// Each line of a tinygltf message.
std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// glTF 2.0 §3.2: asset.version is "<major>.<minor>"; a 2.x reader reads every 2.x file
// (minor versions stay compatible) unless asset.minVersion asks for a newer 2.x.
bool supported_version(const tinygltf::Asset& asset, Reporter& report) {
  // "<digits>.<digits>" as (major, minor); anything else is nullopt.
  auto parse = [](const std::string& v) -> std::optional<std::pair<unsigned long, unsigned long>> {
    const std::size_t dot = v.find('.');
    auto number = [](std::string_view d) -> std::optional<unsigned long> {
      if (d.empty() || d.size() > 9) return std::nullopt;
      unsigned long n = 0;
      for (char ch : d) {
        if (!std::isdigit(static_cast<unsigned char>(ch))) return std::nullopt;
        n = n * 10 + static_cast<unsigned long>(ch - '0');
      }
      return n;
    };
    if (dot == std::string::npos) return std::nullopt;
    const auto major = number(std::string_view(v).substr(0, dot));
    const auto minor = number(std::string_view(v).substr(dot + 1));
    if (!major || !minor) return std::nullopt;
    return std::pair{*major, *minor};
  };
  const auto version = parse(asset.version);
  if (!version || version->first != 2) {
    report(Severity::kError, "unsupported-version", "asset.version",
           "asset.version is \"" + asset.version + "\"; only glTF 2.x is imported" +
               (version && version->first == 1 ? " (convert glTF 1.0 files to 2.0 first)" : ""));
    return false;
  }
  if (!asset.minVersion.empty()) {
    const auto min = parse(asset.minVersion);
    if (!min || min->first != 2 || min->second > 0) {
      report(Severity::kError, "unsupported-version", "asset.minVersion",
             "asset.minVersion is \"" + asset.minVersion +
                 "\"; this importer reads glTF 2.0 (minVersion 2.0)");
      return false;
    }
  }
  return true;
}

// ---- accessors ---------------------------------------------------------------------------

constexpr std::size_t kMaxAccessorCount = std::size_t{1} << 24;
constexpr std::size_t kMaxZeroAccessorCount = std::size_t{1} << 16;

std::size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

std::uint32_t le_bytes(const unsigned char* p, std::size_t n) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= std::uint32_t{p[i]} << (8 * i);
  return v;
}

// One component as a double; normalised integers per glTF §3.11 (max(c / 127, −1), ...).
double component_value(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      const std::uint32_t bits = le_bytes(p, 4);
      float f;
      std::memcpy(&f, &bits, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto c = static_cast<std::int8_t>(p[0]);
      return normalized ? std::max(c / 127.0, -1.0) : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      const auto c = static_cast<std::int16_t>(le_bytes(p, 2));
      return normalized ? std::max(c / 32767.0, -1.0) : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      const auto c = le_bytes(p, 2);
      return normalized ? c / 65535.0 : c;
    }
    default:
      return le_bytes(p, 4);
  }
}

// The bytes [offset, offset + length) of a buffer view, or an error.
struct ViewBytes {
  const unsigned char* data = nullptr;
  std::size_t size = 0;
  std::size_t stride = 0;  // byteStride (0: tightly packed)
};
std::optional<ViewBytes> view_bytes(const tinygltf::Model& m, int view_index, std::string& err) {
  if (view_index < 0 || static_cast<std::size_t>(view_index) >= m.bufferViews.size()) {
    err = "bufferView " + std::to_string(view_index) + " does not exist";
    return std::nullopt;
  }
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(view_index)];
  if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= m.buffers.size()) {
    err = "bufferView " + std::to_string(view_index) + " names buffer " + std::to_string(v.buffer) +
          ", which does not exist";
    return std::nullopt;
  }
  const auto& data = m.buffers[static_cast<std::size_t>(v.buffer)].data;
  if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset) {
    err = "bufferView " + std::to_string(view_index) + " runs past the end of its buffer";
    return std::nullopt;
  }
  return ViewBytes{data.data() + v.byteOffset, v.byteLength, v.byteStride};
}

// Accessor `index` as count × components doubles (row per element). `allowed` lists the
// accepted component types; integer types must be normalised.
std::optional<std::vector<double>> read_accessor(const tinygltf::Model& m, int index, int want_type,
                                                 std::initializer_list<int> allowed,
                                                 std::string& err) {
  if (index < 0 || static_cast<std::size_t>(index) >= m.accessors.size()) {
    err = "accessor " + std::to_string(index) + " does not exist";
    return std::nullopt;
  }
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(index)];
  const std::string name = "accessor " + std::to_string(index);
  if (a.type != want_type) {
    err = name + " has type " + std::to_string(a.type) + ", expected " + std::to_string(want_type);
    return std::nullopt;
  }
  if (std::find(allowed.begin(), allowed.end(), a.componentType) == allowed.end()) {
    err =
        name + " has component type " + std::to_string(a.componentType) + ", not one allowed here";
    return std::nullopt;
  }
  const bool is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
  if (!is_float && !a.normalized) {
    err = name + " holds integers that are not normalized";
    return std::nullopt;
  }
  // Without a bufferView the elements are zeros (sparse values aside): never plausible for an
  // animation in bulk, so such an accessor may not make a big allocation out of a small file.
  if (a.count == 0 || a.count > kMaxAccessorCount ||
      (a.bufferView < 0 && a.count > kMaxZeroAccessorCount)) {
    err = name + " has count " + std::to_string(a.count);
    return std::nullopt;
  }
  const auto ncomp = static_cast<std::size_t>(
      tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type)));
  const std::size_t csize = component_size(a.componentType);
  const std::size_t elem = ncomp * csize;
  std::vector<double> out(a.count * ncomp, 0.0);
  if (a.bufferView >= 0) {
    auto view = view_bytes(m, a.bufferView, err);
    if (!view) return std::nullopt;
    const std::size_t stride = view->stride ? view->stride : elem;
    if (stride < elem || a.byteOffset > view->size || view->size - a.byteOffset < elem ||
        (view->size - a.byteOffset - elem) / stride < a.count - 1) {
      err = name + " runs past the end of its bufferView";
      return std::nullopt;
    }
    for (std::size_t i = 0; i < a.count; ++i) {
      const unsigned char* p = view->data + a.byteOffset + i * stride;
      for (std::size_t c = 0; c < ncomp; ++c)
        out[i * ncomp + c] = component_value(p + c * csize, a.componentType, a.normalized);
    }
  }
  if (a.sparse.isSparse) {
    const auto n = static_cast<std::size_t>(std::max(a.sparse.count, 0));
    const std::size_t isize = component_size(a.sparse.indices.componentType);
    const int itype = a.sparse.indices.componentType;
    const bool index_type_ok = itype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                               itype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                               itype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    if (n == 0 || n > a.count || !index_type_ok || a.sparse.indices.byteOffset < 0 ||
        a.sparse.values.byteOffset < 0) {
      err = name + " has an invalid sparse block";
      return std::nullopt;
    }
    auto iv = view_bytes(m, a.sparse.indices.bufferView, err);
    if (!iv) return std::nullopt;
    auto vv = view_bytes(m, a.sparse.values.bufferView, err);
    if (!vv) return std::nullopt;
    const auto ioff = static_cast<std::size_t>(a.sparse.indices.byteOffset);
    const auto voff = static_cast<std::size_t>(a.sparse.values.byteOffset);
    if (ioff > iv->size || (iv->size - ioff) / isize < n || voff > vv->size ||
        (vv->size - voff) / elem < n) {
      err = name + "'s sparse block runs past the end of its bufferView";
      return std::nullopt;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t target = le_bytes(iv->data + ioff + k * isize, isize);
      if (target >= a.count) {
        err = name + "'s sparse index " + std::to_string(target) + " is out of range";
        return std::nullopt;
      }
      const unsigned char* p = vv->data + voff + k * elem;
      for (std::size_t c = 0; c < ncomp; ++c)
        out[target * ncomp + c] = component_value(p + c * csize, a.componentType, a.normalized);
    }
  }
  return out;
}

// ---- node rest pose ----------------------------------------------------------------------

std::array<double, 4> normalized_quat(std::array<double, 4> q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 1e-12) || !std::isfinite(n)) return {0, 0, 0, 1};
  for (double& c : q) c /= n;
  return q;
}

// Quaternion (x, y, z, w) of an orthonormal column-major 3×3 matrix (Shepperd's method).
std::array<double, 4> quat_from_matrix(const double r[9]) {
  auto m = [r](int row, int col) { return r[col * 3 + row]; };
  const double tr = m(0, 0) + m(1, 1) + m(2, 2);
  std::array<double, 4> q;
  if (tr > 0) {
    const double s = 2 * std::sqrt(tr + 1);
    q = {(m(2, 1) - m(1, 2)) / s, (m(0, 2) - m(2, 0)) / s, (m(1, 0) - m(0, 1)) / s, s / 4};
  } else if (m(0, 0) > m(1, 1) && m(0, 0) > m(2, 2)) {
    const double s = 2 * std::sqrt(1 + m(0, 0) - m(1, 1) - m(2, 2));
    q = {s / 4, (m(0, 1) + m(1, 0)) / s, (m(0, 2) + m(2, 0)) / s, (m(2, 1) - m(1, 2)) / s};
  } else if (m(1, 1) > m(2, 2)) {
    const double s = 2 * std::sqrt(1 + m(1, 1) - m(0, 0) - m(2, 2));
    q = {(m(0, 1) + m(1, 0)) / s, s / 4, (m(1, 2) + m(2, 1)) / s, (m(0, 2) - m(2, 0)) / s};
  } else {
    const double s = 2 * std::sqrt(1 + m(2, 2) - m(0, 0) - m(1, 1));
    q = {(m(0, 2) + m(2, 0)) / s, (m(1, 2) + m(2, 1)) / s, s / 4, (m(1, 0) - m(0, 1)) / s};
  }
  return normalized_quat(q);
}

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
}

// A node's matrix as T·R·S (glTF §3.5.3: matrices of nodes must be decomposable); reports
// shear or a singular matrix.
void decompose_matrix(const std::vector<double>& mat, SourceNode& node, std::size_t index,
                      Reporter& report) {
  const std::string path = at("nodes", index);
  if (mat.size() != 16 || !all_finite(mat)) {
    report(Severity::kError, "bad-node", path, "matrix is not 16 finite numbers; identity used");
    return;
  }
  node.translation = {mat[12], mat[13], mat[14]};
  double r[9];
  for (int c = 0; c < 3; ++c) {
    const double len = std::sqrt(mat[c * 4] * mat[c * 4] + mat[c * 4 + 1] * mat[c * 4 + 1] +
                                 mat[c * 4 + 2] * mat[c * 4 + 2]);
    node.scale[static_cast<std::size_t>(c)] = len;
    for (int k = 0; k < 3; ++k) r[c * 3 + k] = len > 0 ? mat[c * 4 + k] / len : (c == k ? 1 : 0);
  }
  const double det = r[0] * (r[4] * r[8] - r[7] * r[5]) - r[3] * (r[1] * r[8] - r[7] * r[2]) +
                     r[6] * (r[1] * r[5] - r[4] * r[2]);
  if (node.scale[0] == 0 || node.scale[1] == 0 || node.scale[2] == 0) {
    report(Severity::kWarning, "matrix-decomposition", path,
           "matrix is singular; its rotation is taken as identity");
    node.rotation = {0, 0, 0, 1};
    return;
  }
  if (det < 0) {  // a mirror: put it in the X scale
    node.scale[0] = -node.scale[0];
    for (int k = 0; k < 3; ++k) r[k] = -r[k];
  }
  double shear = 0;  // largest |RᵀR − I| entry
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += r[a * 3 + k] * r[b * 3 + k];
      shear = std::max(shear, std::abs(d - (a == b ? 1.0 : 0.0)));
    }
  if (shear > 1e-5)
    report(Severity::kWarning, "matrix-decomposition", path,
           "matrix has shear (|RᵀR − I| up to " + std::to_string(shear) +
               "): T·R·S cannot hold it; the nearest rotation is used");
  node.rotation = quat_from_matrix(r);
}

// ---- hierarchy ---------------------------------------------------------------------------

bool load_nodes(const tinygltf::Model& m, SourceModel& out, Reporter& report) {
  const std::size_t n = m.nodes.size();
  out.nodes.resize(n);
  bool ok = true;
  for (std::size_t i = 0; i < n; ++i) {
    const tinygltf::Node& g = m.nodes[i];
    SourceNode& node = out.nodes[i];
    node.name = g.name;
    const std::string path = at("nodes", i);
    if (!g.matrix.empty()) {
      decompose_matrix(g.matrix, node, i, report);
    } else {
      if (g.translation.size() == 3 && all_finite(g.translation))
        node.translation = {g.translation[0], g.translation[1], g.translation[2]};
      else if (!g.translation.empty())
        report(Severity::kError, "bad-node", path, "translation is not 3 finite numbers");
      if (g.rotation.size() == 4 && all_finite(g.rotation)) {
        node.rotation =
            normalized_quat({g.rotation[0], g.rotation[1], g.rotation[2], g.rotation[3]});
      } else if (!g.rotation.empty()) {
        report(Severity::kError, "bad-node", path, "rotation is not 4 finite numbers");
      }
      if (g.scale.size() == 3 && all_finite(g.scale))
        node.scale = {g.scale[0], g.scale[1], g.scale[2]};
      else if (!g.scale.empty())
        report(Severity::kError, "bad-node", path, "scale is not 3 finite numbers");
    }
    for (int c : g.children) {
      if (c < 0 || static_cast<std::size_t>(c) >= n) {
        report(Severity::kError, "bad-hierarchy", path,
               "child " + std::to_string(c) + " does not exist");
        ok = false;
        continue;
      }
      SourceNode& child = out.nodes[static_cast<std::size_t>(c)];
      if (child.parent >= 0) {
        report(Severity::kError, "bad-hierarchy", at("nodes", static_cast<std::size_t>(c)),
               "node is a child of nodes[" + std::to_string(child.parent) + "] and of nodes[" +
                   std::to_string(i) + "] (glTF nodes form a forest)");
        ok = false;
        continue;
      }
      child.parent = static_cast<int>(i);
      node.children.push_back(c);
    }
  }
  // Cycles: following parents from any node must reach a root within n steps.
  for (std::size_t i = 0; i < n && ok; ++i) {
    int p = out.nodes[i].parent;
    std::size_t steps = 0;
    while (p >= 0 && steps <= n) {
      p = out.nodes[static_cast<std::size_t>(p)].parent;
      ++steps;
    }
    if (p >= 0) {
      report(Severity::kError, "bad-hierarchy", at("nodes", i), "node is in a parent cycle");
      ok = false;
    }
  }
  return ok;
}

void load_scene(const tinygltf::Model& m, SourceModel& out, Reporter& report) {
  const std::size_t n = out.nodes.size();
  if (m.scenes.empty()) {
    for (std::size_t i = 0; i < n; ++i)
      if (out.nodes[i].parent < 0) out.scene_roots.push_back(static_cast<int>(i));
    if (n > 0)
      report(Severity::kInfo, "no-scene", "scenes",
             "the file has no scene; every root node is a scene root");
    return;
  }
  std::size_t s = 0;
  if (m.defaultScene >= 0 && static_cast<std::size_t>(m.defaultScene) < m.scenes.size())
    s = static_cast<std::size_t>(m.defaultScene);
  else if (m.defaultScene >= 0)
    report(Severity::kError, "bad-scene", "scene",
           "scene " + std::to_string(m.defaultScene) + " does not exist; scenes[0] used");
  const tinygltf::Scene& scene = m.scenes[s];
  out.scene_name = scene.name;
  std::set<int> seen;
  for (int r : scene.nodes) {
    if (r < 0 || static_cast<std::size_t>(r) >= n) {
      report(Severity::kError, "bad-scene", at("scenes", s),
             "root node " + std::to_string(r) + " does not exist");
    } else if (out.nodes[static_cast<std::size_t>(r)].parent >= 0) {
      report(Severity::kError, "bad-scene", at("scenes", s),
             "root node " + std::to_string(r) + " has a parent; it stays under its parent");
    } else if (seen.insert(r).second) {
      out.scene_roots.push_back(r);
    }
  }
  for (std::size_t k = 0; k < m.scenes.size(); ++k)
    if (k != s)
      report(Severity::kWarning, "unsupported-scene", at("scenes", k),
             "scene" + name_part(m.scenes[k].name) +
                 " is not imported: the SceneList lists the roots of scenes[" + std::to_string(s) +
                 "] only (all nodes are imported as Objs)");
  // Nodes the scene does not reach are still Objs (hanging on the scene root, unlisted).
  std::vector<char> reached(n, 0);
  std::vector<int> stack(out.scene_roots.begin(), out.scene_roots.end());
  while (!stack.empty()) {
    const auto i = static_cast<std::size_t>(stack.back());
    stack.pop_back();
    if (reached[i]) continue;
    reached[i] = 1;
    for (int c : out.nodes[i].children) stack.push_back(c);
  }
  std::string outside;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!reached[i]) {
      if (count < 8) outside += (count ? ", " : "") + std::to_string(i);
      ++count;
    }
  if (count > 0)
    report(Severity::kInfo, "node-outside-scene", at("scenes", s),
           std::to_string(count) + " node(s) are not in the scene (" + outside +
               (count > 8 ? ", ..." : "") + "); imported as Objs not listed in the SceneList");
}

// ---- what NIFF does not hold -------------------------------------------------------------

void report_unsupported(const tinygltf::Model& m, Reporter& report) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const tinygltf::Node& g = m.nodes[i];
    const std::string path = at("nodes", i);
    if (g.mesh >= 0)
      report(Severity::kWarning, "unsupported-mesh", path,
             "mesh " + std::to_string(g.mesh) +
                 " is not imported (geometry is out of scope); the node is an Obj without a shape");
    if (g.camera >= 0)
      report(Severity::kWarning, "unsupported-camera", path,
             "camera " + std::to_string(g.camera) + " is not imported; the node is an Obj");
    if (g.skin >= 0)
      report(Severity::kWarning, "unsupported-skin", path,
             "skin " + std::to_string(g.skin) + " binding is not imported");
    if (!g.weights.empty())
      report(Severity::kWarning, "unsupported-morph-weights", path,
             std::to_string(g.weights.size()) + " default morph-target weights are not imported");
  }
  for (std::size_t i = 0; i < m.meshes.size(); ++i) {
    std::size_t targets = 0;
    for (const auto& p : m.meshes[i].primitives) targets = std::max(targets, p.targets.size());
    if (targets > 0)
      report(Severity::kWarning, "unsupported-morph-targets", at("meshes", i),
             "mesh" + name_part(m.meshes[i].name) + " has " + std::to_string(targets) +
                 " morph target(s); NIFF animation has no morph channels");
  }
  for (std::size_t i = 0; i < m.skins.size(); ++i)
    report(Severity::kWarning, "unsupported-skin", at("skins", i),
           "skin" + name_part(m.skins[i].name) + " (" + std::to_string(m.skins[i].joints.size()) +
               " joints) is not imported: its joints are ordinary Objs, the bind pose and the "
               "vertex skinning are lost");
  if (!m.cameras.empty())
    report(Severity::kWarning, "unsupported-camera", "cameras",
           std::to_string(m.cameras.size()) + " camera(s) are not imported");
  if (!m.materials.empty() || !m.textures.empty() || !m.images.empty())
    report(Severity::kWarning, "unsupported-material", "materials",
           std::to_string(m.materials.size()) + " material(s), " +
               std::to_string(m.textures.size()) + " texture(s) and " +
               std::to_string(m.images.size()) + " image(s) are not imported");
  for (const std::string& e : m.extensionsUsed) {
    const bool required = std::find(m.extensionsRequired.begin(), m.extensionsRequired.end(), e) !=
                          m.extensionsRequired.end();
    report(Severity::kWarning, "unsupported-extension", "extensionsUsed",
           e + (required ? " (required)" : "") + " is not interpreted");
  }
}

// ---- animation ---------------------------------------------------------------------------

std::optional<Path> path_of(const std::string& s) {
  if (s == "translation") return Path::kTranslation;
  if (s == "rotation") return Path::kRotation;
  if (s == "scale") return Path::kScale;
  return std::nullopt;
}

std::optional<SourceCurve> load_sampler(const tinygltf::Model& m,
                                        const tinygltf::AnimationSampler& s, Path path,
                                        std::string& err) {
  SourceCurve c;
  if (s.interpolation == "LINEAR") {
    c.interp = Interp::kLinear;
  } else if (s.interpolation == "STEP") {
    c.interp = Interp::kStep;
  } else if (s.interpolation == "CUBICSPLINE") {
    c.interp = Interp::kCubic;
  } else {
    err = "interpolation \"" + s.interpolation + "\" is not LINEAR, STEP or CUBICSPLINE";
    return std::nullopt;
  }
  auto times =
      read_accessor(m, s.input, TINYGLTF_TYPE_SCALAR, {TINYGLTF_COMPONENT_TYPE_FLOAT}, err);
  if (!times) {
    err = "input: " + err;
    return std::nullopt;
  }
  for (std::size_t k = 0; k < times->size(); ++k) {
    const double t = (*times)[k];
    if (!std::isfinite(t) || t < 0) {
      err = "input time " + std::to_string(k) + " is " + std::to_string(t) +
            " (times must be finite and not negative)";
      return std::nullopt;
    }
    if (k > 0 && !(t > (*times)[k - 1])) {
      err = "input times do not strictly increase at key " + std::to_string(k);
      return std::nullopt;
    }
  }
  const bool rotation = path == Path::kRotation;
  c.width = rotation ? 4 : 3;
  std::initializer_list<int> float_only = {TINYGLTF_COMPONENT_TYPE_FLOAT};
  std::initializer_list<int> rotation_types = {
      TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
  auto values = read_accessor(m, s.output, rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
                              rotation ? rotation_types : float_only, err);
  if (!values) {
    err = "output: " + err;
    return std::nullopt;
  }
  if (!all_finite(*values)) {
    err = "output holds a value that is not finite";
    return std::nullopt;
  }
  const std::size_t n = times->size(), w = static_cast<std::size_t>(c.width);
  const std::size_t per_key = c.interp == Interp::kCubic ? 3 : 1;
  if (values->size() != n * w * per_key) {
    err = "output has " + std::to_string(values->size() / w) + " elements for " +
          std::to_string(n) + " keys (expected " + std::to_string(n * per_key) + ")";
    return std::nullopt;
  }
  c.times = std::move(*times);
  if (per_key == 1) {
    c.values = std::move(*values);
  } else {  // [in-tangent, value, out-tangent] per key
    c.values.resize(n * w);
    c.in_tangents.resize(n * w);
    c.out_tangents.resize(n * w);
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t j = 0; j < w; ++j) {
        c.in_tangents[k * w + j] = (*values)[(3 * k) * w + j];
        c.values[k * w + j] = (*values)[(3 * k + 1) * w + j];
        c.out_tangents[k * w + j] = (*values)[(3 * k + 2) * w + j];
      }
  }
  return c;
}

// False when the options ask for an animation the file does not have (a usage error).
bool load_animation(const tinygltf::Model& m, const ImportOptions& options, SourceModel& out,
                    Reporter& report) {
  if (m.animations.empty()) {
    report(Severity::kInfo, "no-animation", "animations",
           "the file has no animation; the rest pose is imported as single CONST keys");
    return true;
  }
  if (options.animation >= m.animations.size()) {
    report(Severity::kError, "bad-option", "animations",
           "animation " + std::to_string(options.animation) + " was asked for; the file has " +
               std::to_string(m.animations.size()) + " (0.." +
               std::to_string(m.animations.size() - 1) + ")");
    return false;
  }
  const std::size_t a = options.animation;
  for (std::size_t k = 0; k < m.animations.size(); ++k)
    if (k != a)
      report(Severity::kWarning, "unsupported-animation", at("animations", k),
             "animation" + name_part(m.animations[k].name) +
                 " is not imported: a NIFF file holds one timeline (choose it with --animation " +
                 std::to_string(k) + ")");
  const tinygltf::Animation& anim = m.animations[a];
  out.animation = a;
  out.animation_name = anim.name;
  const std::string apath = at("animations", a);
  std::set<std::pair<int, int>> targets;
  for (std::size_t ci = 0; ci < anim.channels.size(); ++ci) {
    const tinygltf::AnimationChannel& ch = anim.channels[ci];
    const std::string path = apath + "." + at("channels", ci);
    if (ch.target_node < 0) {
      report(Severity::kWarning, "unsupported-animation-pointer", path,
             "channel has no target node (an extension target such as KHR_animation_pointer); "
             "not imported");
      continue;
    }
    if (static_cast<std::size_t>(ch.target_node) >= out.nodes.size()) {
      report(Severity::kError, "bad-channel", path,
             "target node " + std::to_string(ch.target_node) + " does not exist; not imported");
      continue;
    }
    const std::string node_text =
        "nodes[" + std::to_string(ch.target_node) + "]" +
        name_part(out.nodes[static_cast<std::size_t>(ch.target_node)].name);
    if (ch.target_path == "weights") {
      std::size_t keys = 0;
      if (ch.sampler >= 0 && static_cast<std::size_t>(ch.sampler) < anim.samplers.size()) {
        const int input = anim.samplers[static_cast<std::size_t>(ch.sampler)].input;
        if (input >= 0 && static_cast<std::size_t>(input) < m.accessors.size())
          keys = m.accessors[static_cast<std::size_t>(input)].count;
      }
      report(Severity::kWarning, "unsupported-morph-weights", path,
             "morph-target weights of " + node_text + " (" + std::to_string(keys) +
                 " keys) are not imported: NIFF animation has no morph channels");
      continue;
    }
    const auto p = path_of(ch.target_path);
    if (!p) {
      report(
          Severity::kError, "bad-channel", path,
          "target path \"" + ch.target_path + "\" is not translation, rotation, scale or weights");
      continue;
    }
    if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= anim.samplers.size()) {
      report(Severity::kError, "bad-channel", path,
             "sampler " + std::to_string(ch.sampler) + " does not exist; not imported");
      continue;
    }
    if (!targets.insert({ch.target_node, static_cast<int>(*p)}).second) {
      report(Severity::kError, "duplicate-channel", path,
             "a second channel animates " + ch.target_path + " of " + node_text +
                 "; the first one is used");
      continue;
    }
    if (!m.nodes[static_cast<std::size_t>(ch.target_node)].matrix.empty())
      report(Severity::kWarning, "animated-matrix-node", path,
             node_text +
                 " has a matrix and is animated (glTF forbids it); the matrix is "
                 "decomposed to T·R·S and the animated " +
                 ch.target_path + " replaces its part");
    std::string err;
    auto curve = load_sampler(m, anim.samplers[static_cast<std::size_t>(ch.sampler)], *p, err);
    if (!curve) {
      report(Severity::kError, "bad-sampler",
             apath + "." + at("samplers", static_cast<std::size_t>(ch.sampler)),
             err + "; " + ch.target_path + " of " + node_text + " keeps its rest value");
      continue;
    }
    out.channels.push_back({ci, ch.target_node, *p, std::move(*curve)});
  }
  return true;
}

}  // namespace

SourceModel load_source(std::span<const std::uint8_t> bytes,
                        const std::optional<std::filesystem::path>& base_dir,
                        const ImportOptions& options, std::vector<Issue>& issues) {
  Reporter report(issues);
  SourceModel out;
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) {
    report(Severity::kError, "gltf-parse", "", "the file is larger than 4 GiB");
    return out;
  }
  const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  // tinygltf reads any GLB header version with the version-2 layout (a glTF 1.0 binary is
  // KHR_binary_glTF, laid out otherwise) and never looks at asset.version.
  if (glb && bytes.size() >= 8) {
    const std::uint32_t version = le_bytes(bytes.data() + 4, 4);
    if (version != 2) {
      report(Severity::kError, "unsupported-version", "",
             "GLB header version " + std::to_string(version) +
                 "; only GLB version 2 (glTF 2.0) is imported");
      return out;
    }
  }
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&ignore_image, nullptr);
  BufferFiles files{
      base_dir.value_or(std::filesystem::path()), options.allow_external_paths, {}, {}};
  if (base_dir)
    loader.SetFsCallbacks(
        {&buffer_file_exists, &buffer_file_path, &read_buffer_file, &no_file_write, &files});
  else
    loader.SetFsCallbacks(
        {&no_file_exists, &keep_file_path, &no_file_read, &no_file_write, nullptr});
  const std::string dir = base_dir ? std::string(kDirTag) : std::string();
  tinygltf::Model model;
  std::string err, warn;
  const auto size = static_cast<unsigned int>(bytes.size());
  bool loaded = false;
  try {
    loaded = glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), size, dir)
                 : loader.LoadASCIIFromString(
                       &model, &err, &warn, reinterpret_cast<const char*>(bytes.data()), size, dir);
  } catch (const std::exception& e) {  // tinygltf's JSON layer may throw on odd input
    loaded = false;
    err += e.what();
  }
  for (const std::string& w : lines(warn)) report(Severity::kWarning, "gltf-loader", "", w);
  for (const std::string& why : files.refusals)
    report(Severity::kError, "external-path", "buffers", why);
  if (!loaded) {
    const auto errs = lines(err);
    if (errs.empty() && files.refusals.empty())
      report(Severity::kError, "gltf-parse", "", "not a glTF file");
    for (const std::string& e : errs) {
      // tinygltf's "File not found : <uri>" after a refusal only repeats it.
      const bool repeat =
          std::any_of(files.refused_uris.begin(), files.refused_uris.end(),
                      [&e](const std::string& uri) { return e == "File not found : " + uri; });
      if (!repeat) report(Severity::kError, "gltf-parse", "", e);
    }
    return out;
  }
  if (!supported_version(model.asset, report)) return out;
  if (!load_nodes(model, out, report)) return out;
  load_scene(model, out, report);
  report_unsupported(model, report);
  out.ok = load_animation(model, options, out, report);
  return out;
}

}  // namespace niff2::gltf::detail
