// Small non-cryptographic hashes with fixed, documented outputs: the same
// input gives the same number on every platform and in every release, so
// they may name cache files and derive seeds that are written down.
// Pure functions: thread-safe.
#ifndef ENGRAM_COMMON_HASH_H_
#define ENGRAM_COMMON_HASH_H_

#include <cstdint>
#include <string_view>

namespace engram {

/// 64-bit FNV-1a of the bytes of `s`.
inline uint64_t Fnv1a64(std::string_view s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

/// SplitMix64's finaliser: a bijective mix of `x` whose output bits each
/// depend on every input bit (a seed from a small counter or an xor of
/// hashes).
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace engram

#endif  // ENGRAM_COMMON_HASH_H_
