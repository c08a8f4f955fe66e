// glTF accessors → doubles: component types, normalised integers, buffer views and strides, each
// checked against its buffer (glTF 2.0 §3.6, §3.11).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "import/gltf_load_steps.hpp"

namespace niff2::gltf::detail {
namespace {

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

}  // namespace

std::uint32_t le_bytes(const unsigned char* p, std::size_t n) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= std::uint32_t{p[i]} << (8 * i);
  return v;
}

namespace {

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

}  // namespace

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

}  // namespace niff2::gltf::detail
