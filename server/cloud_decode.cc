#include "server/cloud_decode.h"

#include "perception/cloud_io.h"

namespace engram::server {

StatusOr<perception::PointCloud> ParseWirePcd(const std::string& pcd,
                                              const std::string& pointer,
                                              const api::CloudLimits& limits) {
  perception::CloudReadOptions options;
  options.keep_non_finite = true;
  options.max_points = limits.max_points;
  options.max_decoded_bytes =
      limits.max_points * limits.max_pcd_bytes_per_point;
  StatusOr<perception::CloudReadResult> parsed =
      perception::ParsePcd(pcd, options);
  if (!parsed.ok()) {
    const StatusCode code =
        parsed.status().code() == StatusCode::kResourceExhausted
            ? StatusCode::kResourceExhausted
            : StatusCode::kInvalidArgument;
    return Status(code, pointer + "/data: PCD: " + parsed.status().message());
  }
  perception::PointCloud cloud = std::move(parsed->cloud);
  cloud.labels.clear();
  return cloud;
}

StatusOr<perception::PointCloud> ToPointCloud(const api::WireCloud& wire,
                                              const std::string& pointer,
                                              const api::CloudLimits& limits) {
  perception::PointCloud cloud;
  if (wire.encoding == api::CloudEncoding::kPcd) {
    ASSIGN_OR_RETURN(cloud, ParseWirePcd(wire.pcd, pointer, limits));
    std::vector<std::array<double, 3>> points;
    points.reserve(cloud.size());
    for (const perception::Point& p : cloud.points) {
      points.push_back({p.x(), p.y(), p.z()});
    }
    RETURN_IF_ERROR(api::CheckCloudPoints(points, pointer + "/data", limits));
    cloud.width = static_cast<uint32_t>(cloud.size());
    cloud.height = 1;
    return cloud;
  }
  cloud.points.reserve(wire.points.size());
  for (const auto& p : wire.points) cloud.points.emplace_back(p[0], p[1], p[2]);
  if (!wire.colors.empty()) {
    cloud.colors.reserve(wire.colors.size());
    for (const auto& c : wire.colors)
      cloud.colors.push_back({c[0], c[1], c[2]});
  }
  cloud.width = static_cast<uint32_t>(cloud.size());
  cloud.height = 1;
  return cloud;
}

api::WireCloud ToWireCloud(const perception::PointCloud& cloud,
                           const std::string& frame) {
  api::WireCloud wire;
  wire.frame = frame;
  wire.points.reserve(cloud.size());
  for (const perception::Point& p : cloud.points) {
    wire.points.push_back({p.x(), p.y(), p.z()});
  }
  if (cloud.has_colors()) {
    for (const perception::Rgb& c : cloud.colors) {
      wire.colors.push_back({c[0], c[1], c[2]});
    }
  }
  return wire;
}

}  // namespace engram::server
