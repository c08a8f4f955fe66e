// glTF → SourceModel: parse with tinygltf (GLB header, buffer files, asset version), then the
// steps of gltf_load_steps.hpp: nodes and hierarchy, the scene, what NIFF does not hold, the
// animation.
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

#include "import/gltf_load_steps.hpp"

namespace niff2::gltf::detail {
namespace {

using Severity = Diagnostic::Severity;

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
