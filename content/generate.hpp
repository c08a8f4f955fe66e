// Valid NIFF files built in code, for tests, fuzz seeds and benchmarks.
//
//   niff2::File f = niff2::content::make_random_file(42);   // sizes already finalised
//   std::vector<std::uint8_t> bytes = niff2::write_file(f);
//
// Every generator lists every list a file of its version must have, in the physical order of
// niff2-anim-format.md §2.2 (kListTagPhysicalOrder), and calls finalize_sizes() before returning.
// The models are valid in the sense of SEMANTICS.md: in-range links, strictly increasing keys,
// no channel conflicts, constraint bits ⇔ filled slots, no parent conflicts or cycles, complete
// two-joint IK chains, one scale mode per hierarchy. External constraint targets name files that
// are not loaded, so a Scene over a random file may warn `external-unresolved`.
//
// Offsets: a built model has every `offset` field 0, a model the reader produced has the byte
// positions. Compare a built model with its re-read copy after clear_offsets() on the copy.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "niff2/file.hpp"

namespace niff2::content {

// An empty list of the file's lists (opaque ones included): 24 bytes `tag, 24, 24, 0, 0, 0`,
// ColorList and VectorList 28 bytes `tag, 28, 28, 0, 0, 0, 0`; SceneList a 44-byte header.
List make_empty_list(u32 list_tag, bool niff2);

// All 28 lists, empty, with a NIFF 2.0 FileHeader (136 bytes) and a SceneList NIFF2 block.
File make_minimal_niff2();
// All 19 NIFF 1.0 lists, empty, with a 100-byte FileHeader.
File make_minimal_niff1();

// A small NIFF 2.0 scene: `objs` named Objs in a binary-tree hierarchy (Obj i's parent is
// Obj (i-1)/2; Obj 0 hangs on the scene), one AnimGroup per Obj with `keys` HERMITE keys at
// frames 0, 10, 20, ... on RotateX/Y/Z, Translation and UniqueScale (the last key with zero
// differentials), and, when objs >= 2, an OrientationConstraint from the last Obj to Obj 0 (that
// group then keys RotateX, Translation and UniqueScale only). objs >= 1, keys >= 1.
File make_demo_file(std::size_t objs = 4, std::size_t keys = 5);

// A seeded random valid NIFF 2.0 file (a few KB). Over a few dozen seeds it covers every keyed
// channel, every NIFF2 interpolation type, every NIFF 1.0 record type and KEY interpolation,
// every constraint slot with Obj, ChainRoot, Joint, Effector and external targets (with an
// ExternalNameList), IK chains hung on Objs and on the scene, Objs hung on IK nodes, LODs,
// external LODs and objs, all six rotation orders and -0.0 values. Same seed, same file.
File make_random_file(std::uint64_t seed);

// Sets every `offset` field to 0 (the reader fills them in; built models leave them 0).
void clear_offsets(File& file);

// splitmix64: small, seedable, the same sequence on every platform (the generators, seeded
// corruption in tests).
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::uint32_t below(std::size_t n) { return static_cast<std::uint32_t>(next() % n); }  // n > 0

 private:
  std::uint64_t s_;
};

// A big-endian word at `at` of a byte buffer (the caller keeps at + 4 <= size).
std::uint32_t load_be32(const std::vector<std::uint8_t>& b, std::size_t at);
void store_be32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v);

// Builds big-endian byte buffers by hand (for malformed inputs and decoding tests).
class BeBytes {
 public:
  BeBytes& u32_word(std::uint32_t v);
  BeBytes& words(std::initializer_list<std::uint32_t> vs);
  BeBytes& f32(float f);
  BeBytes& bytes(const std::vector<std::uint8_t>& b);
  BeBytes& text(const char* s);  // the characters, no terminator
  BeBytes& append(const BeBytes& other) { return bytes(other.data_); }
  void patch(std::size_t at, std::uint32_t v);
  std::size_t size() const { return data_.size(); }
  const std::vector<std::uint8_t>& data() const { return data_; }

 private:
  std::vector<std::uint8_t> data_;
};

// Hand-built framing: a 136-byte NIFF2 FileHeader (version, file_size 0 until be_file patches
// it, TAG_HEADER, 136, nineteen 0 *_num_byte words, NEB 36, UEB 0, nine 0 words); a list with
// the common header of §2.3 (tag, 24 + 4·n, total size, n, neb_word, ueb_word, the n element
// sizes, the elements, the trailer); and a file: header + lists with file_size patched.
BeBytes be_niff2_header(std::uint32_t version = 0x02010200);
BeBytes be_element_list(std::uint32_t list_tag, const std::vector<BeBytes>& elements,
                        const BeBytes& trailer = {}, std::uint32_t neb_word = 0,
                        std::uint32_t ueb_word = 0);
std::vector<std::uint8_t> be_file(BeBytes header, const std::vector<BeBytes>& lists);

}  // namespace niff2::content
