#include "storage/cloud_blob.h"

#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace engram::storage {
namespace {

constexpr char kMagic[4] = {'E', 'G', 'C', '1'};
constexpr uint32_t kHasColors = 1u;
constexpr size_t kHeaderSize = 16;
constexpr size_t kMaxPoints = size_t{1} << 26;
// Deflate's longest match, 258 bytes, costs at least 2 bits: no zlib stream
// inflates to more than 1032 times its size.
constexpr size_t kMaxDeflateRatio = 1032;

void PutU32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) {
    out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
  }
}

uint32_t GetU32(std::string_view in, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    v |= static_cast<uint32_t>(
             static_cast<unsigned char>(in[at + static_cast<size_t>(i)]))
         << (8 * i);
  }
  return v;
}

void PutF32(std::string& out, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  PutU32(out, bits);
}

float GetF32(std::string_view in, size_t at) {
  const uint32_t bits = GetU32(in, at);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

struct Header {
  uint32_t flags;
  uint32_t count;
  uint32_t payload_size;
};

StatusOr<Header> ReadHeader(std::string_view blob) {
  if (blob.size() < kHeaderSize || std::memcmp(blob.data(), kMagic, 4) != 0) {
    return DataLossError("cloud blob: not an engram cloud (bad header)");
  }
  Header h{GetU32(blob, 4), GetU32(blob, 8), GetU32(blob, 12)};
  if ((h.flags & ~kHasColors) != 0 || h.count > kMaxPoints) {
    return DataLossError("cloud blob: corrupt header");
  }
  const size_t per_point = (h.flags & kHasColors) ? 15 : 12;
  if (h.payload_size != h.count * per_point) {
    return DataLossError("cloud blob: payload size disagrees with point count");
  }
  // Checked before the payload is allocated: a corrupt header of a few
  // bytes would otherwise cost up to 1 GB.
  if (h.payload_size / kMaxDeflateRatio > blob.size() - kHeaderSize) {
    return DataLossError(
        "cloud blob: " + std::to_string(blob.size() - kHeaderSize) +
        " compressed bytes cannot hold a payload of " +
        std::to_string(h.payload_size));
  }
  return h;
}

}  // namespace

StatusOr<std::string> EncodeCloudBlob(const perception::PointCloud& cloud) {
  if (cloud.size() > kMaxPoints) {
    return InvalidArgumentError("cloud blob: too many points (" +
                                std::to_string(cloud.size()) + ")");
  }
  const bool colors = cloud.has_colors();
  if (colors && cloud.colors.size() != cloud.size()) {
    return InvalidArgumentError("cloud blob: colours not parallel to points");
  }
  std::string payload;
  payload.reserve(cloud.size() * (colors ? 15 : 12));
  for (size_t i = 0; i < cloud.size(); ++i) {
    const perception::Point& p = cloud.points[i];
    if (!perception::IsFinite(p)) {
      return InvalidArgumentError("cloud blob: point " + std::to_string(i) +
                                  " is not finite");
    }
    for (int k = 0; k < 3; ++k) {
      const double v = p[k];
      if (std::fabs(v) >
          static_cast<double>(std::numeric_limits<float>::max())) {
        return InvalidArgumentError("cloud blob: point " + std::to_string(i) +
                                    " does not fit in float32");
      }
      PutF32(payload, static_cast<float>(v));
    }
  }
  if (colors) {
    for (const perception::Rgb& c : cloud.colors) {
      for (uint8_t v : c) payload.push_back(static_cast<char>(v));
    }
  }
  uLongf compressed_size = compressBound(static_cast<uLong>(payload.size()));
  std::string out;
  out.reserve(kHeaderSize + compressed_size);
  out.append(kMagic, 4);
  PutU32(out, colors ? kHasColors : 0u);
  PutU32(out, static_cast<uint32_t>(cloud.size()));
  PutU32(out, static_cast<uint32_t>(payload.size()));
  out.resize(kHeaderSize + compressed_size);
  const int rc = compress2(
      reinterpret_cast<Bytef*>(out.data() + kHeaderSize), &compressed_size,
      reinterpret_cast<const Bytef*>(payload.data()),
      static_cast<uLong>(payload.size()), Z_DEFAULT_COMPRESSION);
  if (rc != Z_OK) return InternalError("cloud blob: zlib compress failed");
  out.resize(kHeaderSize + compressed_size);
  return out;
}

StatusOr<size_t> CloudBlobPointCount(std::string_view blob) {
  ASSIGN_OR_RETURN(const Header h, ReadHeader(blob));
  return static_cast<size_t>(h.count);
}

perception::PointCloud AsStored(const perception::PointCloud& cloud) {
  perception::PointCloud out;
  out.points.reserve(cloud.size());
  for (const perception::Point& p : cloud.points) {
    out.points.emplace_back(static_cast<float>(p.x()),
                            static_cast<float>(p.y()),
                            static_cast<float>(p.z()));
  }
  out.colors = cloud.colors;
  out.width = static_cast<uint32_t>(out.size());
  out.height = 1;
  return out;
}

StatusOr<perception::PointCloud> DecodeCloudBlob(std::string_view blob) {
  ASSIGN_OR_RETURN(const Header h, ReadHeader(blob));
  std::string payload(h.payload_size, '\0');
  uLongf size = h.payload_size;
  const int rc =
      uncompress(reinterpret_cast<Bytef*>(payload.data()), &size,
                 reinterpret_cast<const Bytef*>(blob.data() + kHeaderSize),
                 static_cast<uLong>(blob.size() - kHeaderSize));
  if (rc != Z_OK || size != h.payload_size) {
    return DataLossError("cloud blob: corrupt compressed payload");
  }
  perception::PointCloud cloud;
  cloud.points.resize(h.count);
  for (size_t i = 0; i < h.count; ++i) {
    cloud.points[i] =
        perception::Point(GetF32(payload, 12 * i), GetF32(payload, 12 * i + 4),
                          GetF32(payload, 12 * i + 8));
    if (!perception::IsFinite(cloud.points[i])) {
      return DataLossError("cloud blob: non-finite point " + std::to_string(i));
    }
  }
  if (h.flags & kHasColors) {
    cloud.colors.resize(h.count);
    const size_t base = 12 * size_t{h.count};
    for (size_t i = 0; i < h.count; ++i) {
      for (size_t k = 0; k < 3; ++k) {
        cloud.colors[i][k] = static_cast<uint8_t>(payload[base + 3 * i + k]);
      }
    }
  }
  cloud.width = h.count;
  cloud.height = 1;
  return cloud;
}

std::string EncodeFloatBlob(const std::vector<float>& values) {
  std::string out;
  out.reserve(4 * values.size());
  for (float f : values) PutF32(out, f);
  return out;
}

StatusOr<std::vector<float>> DecodeFloatBlob(std::string_view blob) {
  if (blob.size() % 4 != 0) {
    return DataLossError("float blob: size " + std::to_string(blob.size()) +
                         " is not a multiple of 4");
  }
  std::vector<float> values(blob.size() / 4);
  for (size_t i = 0; i < values.size(); ++i) values[i] = GetF32(blob, 4 * i);
  return values;
}

}  // namespace engram::storage
