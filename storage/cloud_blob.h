// Cloud and descriptor blobs: how raw views and descriptors are stored.
//
// The knowledge base keeps every taught view's raw points so that the
// knowledge can be rebuilt when descriptor parameters change.
// A cloud blob is a 16-byte header ("EGC1", flags, point count, payload
// size, little-endian uint32 each) followed by the zlib-compressed payload:
// float32 x, y, z per point, then r, g, b bytes per point when the flags say
// so. Float32 is what sensors and PCD files carry; a view costs 12 bytes per
// point before compression. A descriptor blob is a plain little-endian
// float32 array. Pure functions: thread-safe.
#ifndef ENGRAM_STORAGE_CLOUD_BLOB_H_
#define ENGRAM_STORAGE_CLOUD_BLOB_H_

#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::storage {

/// Encodes the points (rounded to float32) and colours of `cloud`; labels
/// and the organized layout are not kept (a view is an unorganized object).
/// InvalidArgument if a point is non-finite (views are cleaned first) or the
/// cloud has more than 2^26 points.
StatusOr<std::string> EncodeCloudBlob(const perception::PointCloud& cloud);

/// Decodes a blob from EncodeCloudBlob. DataLoss if the bytes are not one
/// (wrong magic, sizes that disagree, corrupt zlib stream).
StatusOr<perception::PointCloud> DecodeCloudBlob(std::string_view blob);

/// `cloud` as a blob keeps it: each coordinate rounded to float32 (colours
/// as they are; labels and the organized layout dropped). What is learned
/// from a cloud is learned from this, so that the knowledge rebuilt from
/// the store at the next start is the knowledge that was acknowledged.
perception::PointCloud AsStored(const perception::PointCloud& cloud);

/// The point count of a blob without decompressing it; DataLoss as above.
StatusOr<size_t> CloudBlobPointCount(std::string_view blob);

std::string EncodeFloatBlob(const std::vector<float>& values);
/// DataLoss if the size is not a multiple of 4.
StatusOr<std::vector<float>> DecodeFloatBlob(std::string_view blob);

}  // namespace engram::storage

#endif  // ENGRAM_STORAGE_CLOUD_BLOB_H_
