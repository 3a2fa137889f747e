// From a request's cloud (api::WireCloud) to a perception::PointCloud.
//
// The api layer decodes JSON points and base64 float32 itself; a "pcd"
// cloud is parsed here with perception::ParsePcd (PCL stays out of api/ and
// of the C++ client), then held to the same rules: finite points, within the
// point limits. Pure: thread-safe.
#ifndef ENGRAM_SERVER_CLOUD_DECODE_H_
#define ENGRAM_SERVER_CLOUD_DECODE_H_

#include <string>

#include "api/cloud.h"
#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::server {

/// `pointer` names the cloud in messages ("/cloud"). Errors as
/// api::DecodeCloud, plus InvalidArgument "<pointer>/data: ..." for a PCD
/// file that does not parse (a lying header, truncated data, no x/y/z).
StatusOr<perception::PointCloud> ToPointCloud(const api::WireCloud& wire,
                                              const std::string& pointer,
                                              const api::CloudLimits& limits);

/// The inverse, for exports: xyz (+ colours) in `frame`.
api::WireCloud ToWireCloud(const perception::PointCloud& cloud,
                           const std::string& frame);

}  // namespace engram::server

#endif  // ENGRAM_SERVER_CLOUD_DECODE_H_
