// Step 3 of compile: key segments → the float records of one track (clip_data.hpp, "tracks").
//
// Invariant: a track's records cover all time, in order (lo = -kBigTime on the first record, hi
// = +kBigTime on the last, each record's hi the next one's lo), and each record's cubic is the
// segment's own cubic re-expanded about the record's float k, each coefficient rounded once.
// A segment is cut into several records only where segment_conditioning asks for it and the
// clip's SplitBudget allows.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "compile/clip_data.hpp"
#include "compile/segment_conditioning.hpp"
#include "niff2/file.hpp"

namespace niff2::compiler {

// A track's first and last record, as float offsets into its class's record table.
using TrackRange = std::pair<std::int32_t, std::int32_t>;

// One component of a track: its keys' interpolation types, values and differentials.
struct Component {
  std::vector<u32> type;
  std::vector<double> value, diff;
};

// Component c of every key, c = 0 .. N - 1, appended to out (values as the file's floats).
template <std::size_t N>
void append_components(const std::vector<Key<N>>& keys, std::vector<Component>& out) {
  for (std::size_t c = 0; c < N; ++c) {
    Component component;
    for (const Key<N>& k : keys) {
      component.type.push_back(k.interpolation);
      component.value.push_back(static_cast<float>(k.value[c]));
      component.diff.push_back(static_cast<float>(k.differential[c]));
    }
    out.push_back(std::move(component));
  }
}

// A constant 0 component over n keys (an absent Euler axis in a merged track).
void append_zero(std::size_t n, std::vector<Component>& out);

// Extra records that splitting ill-conditioned segments may add to a clip (RecordWriter), and what
// it did. The budget keeps a clip's size proportional to its input on adversarial files.
struct SplitBudget {
  std::size_t extra_records = 0;  // left to spend
  std::size_t split = 0;          // segments stored as several records
  std::size_t unsplit = 0;        // segments with a piece that needed splitting but was kept whole
  std::size_t coarse = 0;         // one-frame pieces whose rounding check failed
};

// Whether a NIFF 2.0 track (add's frames and components, ending with key i+1's differential)
// can be stored as key records, whose cubic is built from the keys when read: every segment
// HERMITE, or constant (equal values and zero differentials, which a Hermite cubic holds as
// well); every frame below 2^24 (exact as a float k); values and differentials within ±1e30;
// and each segment keys_conditioned (within `share` of the tolerance), so that no segment would
// need splitting.
bool keys_representable(const std::vector<u32>& frames, const std::vector<Component>& components,
                        std::span<const Measure> measures, double share = 1.0);

class RecordWriter {
 public:
  // measures: how each component's rounding is judged (well_conditioned; kValue if absent).
  RecordWriter(TrackClass track_class, std::vector<float>& out, SplitBudget& budget,
               std::vector<Measure> measures = {})
      : class_(track_class), out_(out), budget_(budget), measures_(std::move(measures)) {}

  TrackClass track_class() const { return class_; }

  // A cubic track over `frames` (strictly increasing) from per-component keys. Segment i ends
  // with key i+1's differential (NIFF 2.0, §8.3) or, given end_tangents, with
  // end_tangents[c][i] (NIFF 1.0, whose record i sets both tangents of its segment).
  TrackRange add(const std::vector<u32>& frames, const std::vector<Component>& components,
                 const std::vector<std::vector<double>>* end_tangents = nullptr);

  // The same track as key records (a key class, clip_data.hpp): record i holds key i's frame,
  // w = 1 / (k_{i+1} − k_i) (0 on the last), values and differentials. Only for a track that
  // keys_representable accepts.
  TrackRange add_keys(const std::vector<u32>& frames, const std::vector<Component>& components);

  // The same track quantised (a quantised key class): record i holds key i's bounds as add_keys
  // writes them, then its grid indices packed (clip_data.hpp, "Quantised key records"). keys:
  // quantise_keys of the track's components (quantise.hpp), for a track that keys_representable
  // accepts.
  TrackRange add_quantised_keys(const std::vector<u32>& frames,
                                const std::vector<std::uint32_t>& index,
                                const std::vector<std::int16_t>& diff);

  // NIFF 1.0 KEY records (increasing keys), §2.1.
  TrackRange add_niff1_key(const AnimGroup& g);

  // NIFF 1.0 STATIC (record 0) and FULL (record clamp(floor(t), 0, n − 1): [i, i + 1)).
  TrackRange add_niff1_hold(const AnimGroup& g);

 private:
  std::int32_t next() const { return static_cast<std::int32_t>(out_.size()); }
  void push_pieces(float lo, double k0, double a, double b, const std::vector<Polynomial>& polys,
                   bool& kept_whole);
  void push(float lo, float hi, float k, const std::vector<Polynomial>& polys);
  void push_key_bounds(const std::vector<u32>& frames, std::size_t i);

  TrackClass class_;
  std::vector<float>& out_;
  SplitBudget& budget_;
  std::vector<Measure> measures_;
};

}  // namespace niff2::compiler
