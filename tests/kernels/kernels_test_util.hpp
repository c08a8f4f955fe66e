// Shared helpers of the tests/kernels/ suites (kernels_test.cpp, kernel_bodies_test.cpp): the ISA
// parameter, SoA plane sets, the SEMANTICS §7 tolerance, a bitwise comparison across ISAs and the
// Euler order words.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "float_bits.hpp"
#include "kernels/kernels.hpp"
#include "simd/implementation.hpp"
#include "simd/isa.hpp"

namespace niff2::kernels::testing {

using simd::Implementation;
using simd::Isa;
using simd::isa_name;

inline const Isa kAllIsas[] = {Isa::kScalar, Isa::kSse2, Isa::kAvx2, Isa::kAvx512};

inline std::string isa_param_name(const ::testing::TestParamInfo<Isa>& info) {
  return std::string(isa_name(info.param));
}

// Base of the per-ISA suites: skips the test when this CPU cannot run the ISA.
class KernelIsaFixture : public ::testing::TestWithParam<Isa> {
 protected:
  void SetUp() override {
    implementation_ = simd::implementation_for(GetParam());
    if (implementation_ == nullptr) GTEST_SKIP() << "this CPU cannot run " << isa_name(GetParam());
  }
  const Implementation& k() const { return *implementation_; }

 private:
  const Implementation* implementation_ = nullptr;
};

// `count` planes of `n` floats each, 64-byte aligned and padded to 16 floats, surrounded by a
// canary so writes past n are detected.
class Planes {
 public:
  static constexpr float kCanary = -12345.678f;
  Planes(std::size_t count, std::size_t n) : n_(n), stride_(plane_stride(n) + kPlanePadding) {
    data_.assign(count * stride_, kCanary);
    count_ = count;
  }
  float* operator[](std::size_t p) { return data_.data() + p * stride_; }
  const float* operator[](std::size_t p) const { return data_.data() + p * stride_; }
  std::size_t count() const { return count_; }
  std::size_t n() const { return n_; }
  // True when nothing after element n of any plane was written.
  bool canaries_intact() const {
    for (std::size_t p = 0; p < count_; ++p) {
      for (std::size_t j = n_; j < stride_; ++j) {
        if (std::memcmp(&data_[p * stride_ + j], &kCanary, sizeof(float)) != 0) return false;
      }
    }
    return true;
  }
  // Bitwise equality of the first n elements of every plane.
  bool same_bits(const Planes& other) const {
    if (other.count_ != count_ || other.n_ != n_) return false;
    for (std::size_t p = 0; p < count_; ++p) {
      if (std::memcmp((*this)[p], other[p], n_ * sizeof(float)) != 0) return false;
    }
    return true;
  }
  // Equality of the first n elements of every plane by testlib::canonical_bits: bit for bit,
  // except that every NaN is one value (testlib/float_bits.hpp says why).
  bool same_values(const Planes& other) const {
    if (other.count_ != count_ || other.n_ != n_) return false;
    for (std::size_t p = 0; p < count_; ++p)
      for (std::size_t j = 0; j < n_; ++j)
        if (testlib::canonical_bits((*this)[p][j]) != testlib::canonical_bits(other[p][j]))
          return false;
    return true;
  }
  void fill_uniform(std::mt19937& rng, float lo, float hi) {
    std::uniform_real_distribution<float> d(lo, hi);
    for (std::size_t p = 0; p < count_; ++p) {
      for (std::size_t j = 0; j < n_; ++j) (*this)[p][j] = d(rng);
    }
  }

 private:
  std::size_t n_ = 0;
  std::size_t stride_ = 0;
  std::size_t count_ = 0;
  FloatBuffer data_;
};

// SEMANTICS §7: |got - want| <= 1e-4 * max(1, |want|).
inline ::testing::AssertionResult near_semantics(double got, double want) {
  if (std::fabs(got - want) <= 1e-4 * std::max(1.0, std::fabs(want))) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "got " << got << ", want " << want;
}

// Stream counts that exercise full vectors of every width and partial tails.
inline const std::size_t kTailCounts[] = {1, 3, 7, 8, 15, 16, 17, 31, 33, 100, 1027};

// All six valid order words: every assignment of ranks 1..3 to X, Y, Z.
inline std::vector<std::uint32_t> all_order_words() {
  std::vector<std::uint32_t> words;
  int r[3] = {1, 2, 3};
  do {
    words.push_back(static_cast<std::uint32_t>(r[0] << 16 | r[1] << 8 | r[2]));
  } while (std::next_permutation(r, r + 3));
  return words;
}

// The ISAs this CPU can run, scalar first.
inline std::vector<const Implementation*> supported_implementations() {
  std::vector<const Implementation*> out;
  for (Isa isa : simd::supported_isas()) out.push_back(simd::implementation_for(isa));
  return out;
}

}  // namespace niff2::kernels::testing
