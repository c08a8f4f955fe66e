// Determinism: every ISA this CPU can run returns bitwise the same outputs as the scalar path
// (memcmp), for every kernel, on random data with tails, degenerate OrientationXY inputs and
// large angles. Run under qemu -cpu Nehalem / Haswell to cover the SSE2 and AVX2 paths on an
// AVX-512 host (the top-level test CMake does).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels_test_util.hpp"

namespace niff2::kernels::testing {
namespace {

// Runs `run(table, in, out)` for every supported ISA on copies of the same inputs and compares
// every output bit with the scalar path's. Returns the number of ISAs compared.
int expect_same_bits_everywhere(
    const Planes& in, std::size_t out_planes,
    const std::function<void(const KernelTable&, Planes&, Planes&)>& run, const std::string& what) {
  const std::size_t n = in.n();
  Planes scalar_in = in;
  Planes scalar_out(out_planes, n);
  run(*kernels_for(Isa::kScalar), scalar_in, scalar_out);
  int compared = 0;
  for (const KernelTable* t : supported_tables()) {
    Planes isa_in = in;
    Planes isa_out(out_planes, n);
    run(*t, isa_in, isa_out);
    EXPECT_TRUE(isa_out.same_bits(scalar_out))
        << what << ": " << isa_name(t->isa) << " differs from scalar, n = " << n;
    EXPECT_TRUE(isa_out.canaries_intact()) << what << ": " << isa_name(t->isa) << " n " << n;
    EXPECT_TRUE(isa_in.same_bits(in)) << what << ": " << isa_name(t->isa) << " wrote its input";
    ++compared;
  }
  return compared;
}

std::size_t bitwise_counts[] = {1, 5, 15, 16, 17, 47, 64, 333, 4099};

TEST(KernelBitwise, SupportedIsasIncludeScalar) {
  // Guards against a vacuous comparison: the list always has scalar, and on x86-64 sse2.
  const auto tables = supported_tables();
  ASSERT_GE(tables.size(), 1u);
  EXPECT_EQ(tables.front()->isa, Isa::kScalar);
#if defined(__x86_64__)
  EXPECT_GE(tables.size(), 2u);
#endif
}

TEST(KernelBitwise, Cubic) {
  std::mt19937 rng(51);
  for (std::size_t n : bitwise_counts) {
    Planes in(6, n);
    in.fill_uniform(rng, -50, 50);
    expect_same_bits_everywhere(
        in, 1,
        [n](const KernelTable& k, Planes& i, Planes& o) {
          k.cubic({n, i[0], i[1], {i[2], i[3], i[4], i[5]}, o[0]});
        },
        "cubic");
  }
}

TEST(KernelBitwise, CubicIndexed) {
  std::mt19937 rng(52);
  const std::size_t segments = 97;
  Planes table(5, segments);
  table.fill_uniform(rng, -20, 20);
  for (std::size_t n : bitwise_counts) {
    Planes in(1, n);
    in.fill_uniform(rng, 0, 100);
    IndexBuffer seg(n);
    std::uniform_int_distribution<std::int32_t> pick(0, static_cast<std::int32_t>(segments) - 1);
    for (auto& s : seg) s = pick(rng);
    expect_same_bits_everywhere(
        in, 1,
        [&](const KernelTable& k, Planes& i, Planes& o) {
          k.cubic_indexed(
              {n, i[0], seg.data(), table[0], {table[1], table[2], table[3], table[4]}, o[0]});
        },
        "cubic_indexed");
  }
}

TEST(KernelBitwise, Cubic3) {
  std::mt19937 rng(53);
  for (std::size_t n : bitwise_counts) {
    Planes in(14, n);
    in.fill_uniform(rng, -50, 50);
    expect_same_bits_everywhere(
        in, 3,
        [n](const KernelTable& k, Planes& i, Planes& o) {
          Cubic3Args a;
          a.n = n;
          a.t = i[0];
          a.k = i[1];
          for (int comp = 0; comp < 3; ++comp) {
            for (int p = 0; p < 4; ++p) a.c[p][comp] = i[2 + 4 * comp + p];
            a.out[comp] = o[comp];
          }
          k.cubic3(a);
        },
        "cubic3");
  }
}

void run_orthonormalize(const KernelTable& k, Planes& i, Planes& o) {
  k.orthonormalize_xy({i.n(),
                       {i[0], i[1], i[2]},
                       {i[3], i[4], i[5]},
                       {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}});
}

TEST(KernelBitwise, OrthonormalizeRandom) {
  std::mt19937 rng(54);
  for (std::size_t n : bitwise_counts) {
    Planes in(6, n);
    in.fill_uniform(rng, -3, 3);
    expect_same_bits_everywhere(in, 9, run_orthonormalize, "orthonormalize");
  }
}

TEST(KernelBitwise, OrthonormalizeDegenerate) {
  // Zero and tiny X, Y parallel / antiparallel / zero, axis ties, and near-threshold residuals,
  // mixed with ordinary lanes so every vector has both kinds.
  std::mt19937 rng(55);
  const float special[][6] = {
      {0, 0, 0, 0, 1, 0},         {0, 0, 0, 0, 0, 0},         {0, 0, 0, 3, 0, 0},
      {1, 0, 0, 2, 0, 0},         {0, 1, 0, 0, -4, 0},        {0, 0, 2, 0, 0, 1},
      {1, 1, 1, 2, 2, 2},         {1, 1, 0, -1, -1, 0},       {0, 1, 1, 0, 0.5f, 0.5f},
      {1, 0, 1, 3, 0, 3},         {1, 2, 3, 0, 0, 0},         {1e-7f, 0, 0, 0, 1, 0},
      {5e-7f, 5e-7f, 0, 1, 1, 0}, {1, 0, 0, 1, 9e-7f, 0},     {1, 0, 0, 1, 1.1e-6f, 0},
      {-1, -1, -1, 1, 1, 1},      {1e-6f, 0, 0, 0, 0, 1e-6f}, {0.6f, 0.8f, 0, 1.2f, 1.6f, 0},
  };
  const std::size_t kinds = std::size(special);
  for (std::size_t n : {kinds, std::size_t{64}, std::size_t{129}}) {
    Planes in(6, n);
    in.fill_uniform(rng, -1, 1);
    for (std::size_t j = 0; j < n; ++j) {
      if (j % 3 == 2 && n != kinds) continue;  // keep some random lanes
      for (int p = 0; p < 6; ++p) in[p][j] = special[j % kinds][p];
    }
    expect_same_bits_everywhere(in, 9, run_orthonormalize, "orthonormalize degenerate");
  }
}

TEST(KernelBitwise, SincosLargeAngles) {
  std::mt19937 rng(56);
  // 1e7 and 1e30: outside the accurate range, still deterministic.
  for (float range : {3.2f, 100.0f, 1e4f, 1e5f, 1e7f, 1e30f}) {
    for (std::size_t n : bitwise_counts) {
      Planes in(1, n);
      in.fill_uniform(rng, -range, range);
      for (std::size_t j = 0; j < n; j += 7) {  // multiples of π/4 and exact ties of the rounding
        in[0][j] = static_cast<float>(static_cast<double>(j) * M_PI / 4);
      }
      expect_same_bits_everywhere(
          in, 2,
          [n](const KernelTable& k, Planes& i, Planes& o) {
            k.sincos({n, i[0], o[0], o[1]});
          },
          "sincos range " + std::to_string(range));
    }
  }
}

TEST(KernelBitwise, EulerAllOrdersLargeAngles) {
  std::mt19937 rng(57);
  for (int order = 0; order < kEulerOrderCount; ++order) {
    for (std::size_t n : bitwise_counts) {
      Planes in(3, n);
      in.fill_uniform(rng, -1e4f, 1e4f);
      expect_same_bits_everywhere(
          in, 9,
          [n, order](const KernelTable& k, Planes& i, Planes& o) {
            k.euler({n,
                     static_cast<EulerOrder>(order),
                     {i[0], i[1], i[2]},
                     {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}});
          },
          "euler order " + std::to_string(order));
    }
  }
}

TEST(KernelBitwise, RotateAxis) {
  std::mt19937 rng(58);
  for (std::size_t n : bitwise_counts) {
    Planes in(7, n);
    in.fill_uniform(rng, -2, 2);
    for (std::size_t j = 0; j < n; j += 4) {  // degenerate axes, some with a degenerate fallback
      in[0][j] = in[1][j] = in[2][j] = 0;
      if (j % 8 == 0) in[4][j] = in[5][j] = in[6][j] = 1e-9f;
    }
    for (bool fallback : {false, true}) {
      expect_same_bits_everywhere(
          in, 9,
          [n, fallback](const KernelTable& k, Planes& i, Planes& o) {
            RotateAxisArgs a{n,
                             {i[0], i[1], i[2]},
                             i[3],
                             {nullptr, nullptr, nullptr},
                             {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}};
            if (fallback) {
              for (int p = 0; p < 3; ++p) a.fallback_axis[p] = i[4 + p];
            }
            k.rotate_axis(a);
          },
          fallback ? "rotate_axis with fallback" : "rotate_axis");
    }
  }
}

TEST(KernelBitwise, ComposeTrsAndAffine) {
  std::mt19937 rng(59);
  for (std::size_t n : bitwise_counts) {
    Planes in(24, n);
    in.fill_uniform(rng, -10, 10);
    expect_same_bits_everywhere(
        in, 12,
        [n](const KernelTable& k, Planes& i, Planes& o) {
          ComposeTrsArgs a;
          a.n = n;
          for (int p = 0; p < 3; ++p) a.t[p] = i[p];
          for (int p = 0; p < 9; ++p) a.r[p] = i[3 + p];
          for (int p = 0; p < 3; ++p) a.s[p] = i[12 + p];
          for (int p = 0; p < 12; ++p) a.m[p] = o[p];
          k.compose_trs(a);
        },
        "compose_trs");
    expect_same_bits_everywhere(
        in, 12,
        [n](const KernelTable& k, Planes& i, Planes& o) {
          ComposeAffineArgs a;
          a.n = n;
          for (int p = 0; p < 12; ++p) {
            a.parent[p] = i[p];
            a.local[p] = i[12 + p];
            a.out[p] = o[p];
          }
          k.compose_affine(a);
        },
        "compose_affine");
  }
}

}  // namespace
}  // namespace niff2::kernels::testing
