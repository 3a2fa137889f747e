// The byte layout of the binary cloud encodings xyz32 and xyzrgb32: per
// point float32 x, y, z (12 bytes), and for xyzrgb32 then r, g, b as float32
// in 0..255 (24 bytes in all). Every float is IEEE 754 binary32 stored
// little-endian (least significant byte first) whatever the host's byte
// order, so a big-endian robot and engram read the same bytes alike.
//
// This is the one place that reads and writes those bytes; base64 is
// api/base64.h, and what a point may hold (finite coordinates, colours in
// 0..255) is the caller's rule: api::DecodeCloud refuses NaN, an organized
// scene keeps it. The per-point readers are inline because a 640x480 scene
// reads 307200 points through them. Pure functions: thread-safe.
#ifndef ENGRAM_API_FLOAT_CLOUD_CODEC_H_
#define ENGRAM_API_FLOAT_CLOUD_CODEC_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "common/status.h"

namespace engram::api {

/// What each point of a binary cloud holds.
enum class FloatCloudLayout {
  kXyz,     ///< xyz32: x, y, z.
  kXyzRgb,  ///< xyzrgb32: x, y, z, r, g, b.
};

/// Bytes per point: 12 for kXyz, 24 for kXyzRgb.
constexpr size_t FloatPointBytes(FloatCloudLayout layout) {
  return layout == FloatCloudLayout::kXyzRgb ? 24 : 12;
}

// Written out byte by byte (no loop): GCC and Clang turn these into one
// plain load or store on a little-endian host, a byte swap on a big-endian
// one.

/// The float32 stored little-endian in the 4 bytes at `p`.
inline float LoadFloat32Le(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  const uint32_t bits = uint32_t{b[0]} | uint32_t{b[1]} << 8 |
                        uint32_t{b[2]} << 16 | uint32_t{b[3]} << 24;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

/// Stores `f` little-endian in the 4 bytes at `p`.
inline void StoreFloat32Le(float f, char* p) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  p[0] = static_cast<char>(bits & 0xffu);
  p[1] = static_cast<char>((bits >> 8) & 0xffu);
  p[2] = static_cast<char>((bits >> 16) & 0xffu);
  p[3] = static_cast<char>((bits >> 24) & 0xffu);
}

/// The number of points in `byte_count` bytes of `layout`. InvalidArgument
/// "<pointer>: N bytes is not a whole number of S-byte points" when
/// byte_count is not a multiple of FloatPointBytes(layout).
StatusOr<size_t> FloatCloudPointCount(size_t byte_count,
                                      FloatCloudLayout layout,
                                      const std::string& pointer);

/// x, y, z of point `i` of `bytes`.
/// @pre (i + 1) * FloatPointBytes(layout) <= bytes.size().
inline std::array<float, 3> ReadFloatXyz(std::string_view bytes,
                                         FloatCloudLayout layout, size_t i) {
  const char* p = bytes.data() + i * FloatPointBytes(layout);
  return {LoadFloat32Le(p), LoadFloat32Le(p + 4), LoadFloat32Le(p + 8)};
}

/// r, g, b (as sent: float32, not yet checked against 0..255) of point `i`
/// of an xyzrgb32 byte string.
/// @pre (i + 1) * 24 <= bytes.size().
inline std::array<float, 3> ReadFloatRgb(std::string_view bytes, size_t i) {
  const char* p =
      bytes.data() + i * FloatPointBytes(FloatCloudLayout::kXyzRgb) + 12;
  return {LoadFloat32Le(p), LoadFloat32Le(p + 4), LoadFloat32Le(p + 8)};
}

/// Appends one point of `layout` to `bytes`; `rgb` is written only for
/// kXyzRgb.
void AppendFloatPoint(std::string& bytes, FloatCloudLayout layout,
                      const std::array<float, 3>& xyz,
                      const std::array<float, 3>& rgb = {0.0f, 0.0f, 0.0f});

}  // namespace engram::api

#endif  // ENGRAM_API_FLOAT_CLOUD_CODEC_H_
