// SEMANTICS.md §1 (time and keys) and §8.1–8.3: sampling a NIFF 2.0 key array at frame t.
#include <cstddef>

#include "reference/rules.hpp"

namespace niff2::reference {

namespace {

// §1 Hermite basis.
double h00(double tau) {
  return 2 * tau * tau * tau - 3 * tau * tau + 1;
}
double h01(double tau) {
  return -2 * tau * tau * tau + 3 * tau * tau;
}
double h10(double tau) {
  return tau * tau * tau - 2 * tau * tau + tau;
}
double h11(double tau) {
  return tau * tau * tau - tau * tau;
}

template <std::size_t N>
std::array<double, N> values_of(const Key<N>& k) {
  std::array<double, N> out{};
  for (std::size_t j = 0; j < N; ++j) out[j] = static_cast<double>(static_cast<float>(k.value[j]));
  return out;
}

template <std::size_t N>
std::array<double, N> differentials_of(const Key<N>& k) {
  std::array<double, N> out{};
  for (std::size_t j = 0; j < N; ++j)
    out[j] = static_cast<double>(static_cast<float>(k.differential[j]));
  return out;
}

}  // namespace

template <std::size_t N>
bool keys_increasing(const std::vector<Key<N>>& keys) {
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (!(keys[i - 1].key < keys[i].key)) return false;
  return true;
}

// §1: t ≤ k_0 → key 0; t ≥ k_{n−1} → the last key; otherwise the i with k_i ≤ t < k_{i+1}.
// A t that is not a number compares false everywhere and is treated as t ≤ k_0.
template <std::size_t N>
std::size_t segment_index(const std::vector<Key<N>>& keys, double t) {
  if (keys.empty()) return 0;
  const std::size_t n = keys.size();
  if (!(t > static_cast<double>(keys.front().key))) return 0;
  if (t >= static_cast<double>(keys.back().key)) return n - 1;
  // Binary search for the last i with k_i ≤ t (k_0 < t < k_{n−1} here, so 0 ≤ i < n−1).
  std::size_t lo = 0, hi = n - 1;  // invariant: k_lo ≤ t < k_hi
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (static_cast<double>(keys[mid].key) <= t)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

template <std::size_t N>
std::optional<std::array<double, N>> sample_keys(const std::vector<Key<N>>& keys, double t) {
  if (keys.empty() || !keys_increasing(keys)) return std::nullopt;  // §8.1: absent
  return sample_increasing_keys(keys, t);
}

template <std::size_t N>
std::array<double, N> sample_increasing_keys(const std::vector<Key<N>>& keys, double t) {
  const std::size_t n = keys.size();
  const std::size_t i = segment_index(keys, t);
  const Key<N>& ki = keys[i];
  const std::array<double, N> pi = values_of(ki);
  // Clamped before the first key or at/after the last one (§1).
  if (i == n - 1 || !(t > static_cast<double>(ki.key))) return pi;

  const Key<N>& kn = keys[i + 1];
  const double d = static_cast<double>(kn.key) - static_cast<double>(ki.key);
  const double tau = (t - static_cast<double>(ki.key)) / d;
  const std::array<double, N> pn = values_of(kn);
  std::array<double, N> out = pi;
  switch (ki.interpolation) {  // the segment uses key i's type (§1)
    case interp::kConst:       // p_i
    case interp::kFull:        // p_i, held between frames
      break;
    case interp::kLinear:
      for (std::size_t j = 0; j < N; ++j) out[j] = pi[j] + tau * (pn[j] - pi[j]);
      break;
    case interp::kHermite: {
      // §8.3: v_{i+1} is read from key i+1 whatever that key's own type.
      const std::array<double, N> vi = differentials_of(ki);
      const std::array<double, N> vn = differentials_of(kn);
      for (std::size_t j = 0; j < N; ++j)
        out[j] = h00(tau) * pi[j] + h01(tau) * pn[j] + d * (h10(tau) * vi[j] + h11(tau) * vn[j]);
      break;
    }
    default:  // §8.2: an unknown type holds p_i
      break;
  }
  return out;
}

// Explicit instantiations for the key sizes of the file model (§7.3 of the format notes).
#define NIFF2_INSTANTIATE_SAMPLING(N)                                                      \
  template bool keys_increasing<N>(const std::vector<Key<N>>&);                            \
  template std::size_t segment_index<N>(const std::vector<Key<N>>&, double);               \
  template std::optional<std::array<double, N>> sample_keys<N>(const std::vector<Key<N>>&, \
                                                               double);                    \
  template std::array<double, N> sample_increasing_keys<N>(const std::vector<Key<N>>&, double);
NIFF2_INSTANTIATE_SAMPLING(1)
NIFF2_INSTANTIATE_SAMPLING(3)
NIFF2_INSTANTIATE_SAMPLING(4)
NIFF2_INSTANTIATE_SAMPLING(6)
#undef NIFF2_INSTANTIATE_SAMPLING

}  // namespace niff2::reference
