// `engram describe FILE [--bins N] [--table-normal x,y,z] [--sign-rule R]`
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common/flags.h"
#include "perception/cloud_io.h"
#include "perception/good.h"
#include "tools/commands.h"

namespace engram::tools {
namespace {

constexpr const char* kDescribeUsage =
    "usage: engram describe FILE [--bins N] [--table-normal x,y,z]\n"
    "                            [--sign-rule third_moment|per_axis_count|"
    "published]\n"
    "Prints GOOD of the point cloud in FILE (.pcd, .ply, or Washington .txt)\n"
    "as JSON: descriptor, transform (4x4 row-major, points into the object\n"
    "frame), box_dimensions, box_center, projection_order. With\n"
    "--table-normal it computes table-frame GOOD (the affordance path).\n";

}  // namespace

int RunDescribe(const std::vector<std::string>& args) {
  auto flags =
      Flags::Parse(args, {"bins", "table-normal", "sign-rule"}, {"help"});
  if (!flags.ok()) {
    std::fprintf(stderr, "engram describe: %s\n%s",
                 flags.status().message().c_str(), kDescribeUsage);
    return kExitUsage;
  }
  if (flags->Has("help")) {
    std::fputs(kDescribeUsage, stdout);
    return kExitOk;
  }
  if (flags->positional().size() != 1) {
    std::fprintf(stderr, "engram describe: give exactly one FILE\n%s",
                 kDescribeUsage);
    return kExitUsage;
  }
  perception::GoodParams params;
  auto bins = flags->GetInt("bins", params.bins);
  if (!bins.ok() || *bins < 1 || *bins > perception::kMaxGoodBins) {
    std::fprintf(stderr,
                 "engram describe: --bins must be an integer in 1..%d\n",
                 perception::kMaxGoodBins);
    return kExitUsage;
  }
  params.bins = static_cast<int>(*bins);
  if (auto rule = flags->Get("sign-rule")) {
    auto parsed = perception::ParseSignRule(*rule);
    if (!parsed.ok()) {
      std::fprintf(stderr, "engram describe: --sign-rule: %s\n",
                   parsed.status().message().c_str());
      return kExitUsage;
    }
    params.sign_rule = *parsed;
  }
  std::optional<Eigen::Vector3d> normal;
  if (flags->Has("table-normal")) {
    auto v = flags->GetDoubles("table-normal", 3);
    if (!v.ok()) {
      std::fprintf(stderr, "engram describe: %s\n",
                   v.status().message().c_str());
      return kExitUsage;
    }
    normal = Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
  }
  auto loaded = perception::ReadPointCloudFile(flags->positional()[0]);
  if (!loaded.ok()) {
    std::fprintf(stderr, "engram describe: %s\n",
                 loaded.status().ToString().c_str());
    return kExitFailure;
  }
  auto good = normal
                  ? perception::ComputeTableGood(loaded->cloud, *normal, params)
                  : perception::ComputeGood(loaded->cloud, params);
  if (!good.ok()) {
    std::fprintf(stderr, "engram describe: %s\n",
                 good.status().ToString().c_str());
    return kExitFailure;
  }
  nlohmann::json out;
  out["file"] = flags->positional()[0];
  out["points"] = loaded->cloud.size();
  out["non_finite_dropped"] = loaded->non_finite;
  out["points_used"] = good->points_used;
  out["variant"] = normal ? "table_frame_good" : "good";
  out["bins"] = good->bins;
  out["sign_rule"] = std::string(perception::SignRuleName(params.sign_rule));
  out["descriptor"] = good->histogram;
  nlohmann::json transform = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) transform.push_back(good->transform(r, c));
  }
  out["transform"] = transform;
  out["box_dimensions"] = {good->box_dimensions.x(), good->box_dimensions.y(),
                           good->box_dimensions.z()};
  out["box_center"] = {good->box_center.x(), good->box_center.y(),
                       good->box_center.z()};
  nlohmann::json order = nlohmann::json::array();
  for (auto p : good->projection_order) {
    order.push_back(std::string(perception::ProjectionName(p)));
  }
  out["projection_order"] = order;
  std::cout << out.dump(2) << "\n";
  return kExitOk;
}

}  // namespace engram::tools
