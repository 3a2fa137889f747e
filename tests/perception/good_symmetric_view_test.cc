// Table-frame GOOD on views that are mirror-symmetric along one table axis:
// the visible half of an upright cylinder seen from a robot's head. Along
// the table frame's X (across the line of sight) such a view is symmetric,
// so the third moment of X is noise; along Y it is one-sided. The sign rule
// must not let the noise decide (docs/descriptors.md).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/check.h"
#include "common/random.h"
#include "perception/good.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::perception {
namespace {

// What a depth camera at `eye` looking at `target` (640 x 480, focal 525
// px, the Kinect of the data generator) sees of an upright cylinder with
// its base centred at `base` (table z = 0): rays against the side and the
// top cap, depth noise `sigma` metres along each ray.
PointCloud CylinderView(double radius, double height,
                        const Eigen::Vector3d& base, const Eigen::Vector3d& eye,
                        const Eigen::Vector3d& target, double sigma, Rng& rng) {
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right =
      forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  PointCloud view;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d ray =
          (forward + (u - 319.5) / 525.0 * right + (v - 239.5) / 525.0 * down)
              .normalized();
      const Eigen::Vector3d o = eye - base;
      double best = std::numeric_limits<double>::infinity();
      // The side: |(o + t ray)_xy| = radius, 0 <= z <= height.
      const double a = ray.head<2>().squaredNorm();
      const double b = 2.0 * o.head<2>().dot(ray.head<2>());
      const double c = o.head<2>().squaredNorm() - radius * radius;
      const double disc = b * b - 4.0 * a * c;
      if (a > 0.0 && disc >= 0.0) {
        const double t = (-b - std::sqrt(disc)) / (2.0 * a);
        const double z = o.z() + t * ray.z();
        if (t > 0.0 && z >= 0.0 && z <= height) best = t;
      }
      // The top cap.
      if (ray.z() < 0.0) {
        const double t = (height - o.z()) / ray.z();
        if ((o + t * ray).head<2>().norm() <= radius && t < best) best = t;
      }
      if (!std::isfinite(best)) continue;
      view.points.push_back(eye + (best + sigma * rng.Normal()) * ray);
    }
  }
  return view;
}

double MaxPairwiseL1(const std::vector<GoodDescriptor>& views) {
  double worst = 0.0;
  for (size_t i = 0; i < views.size(); ++i) {
    for (size_t j = i + 1; j < views.size(); ++j) {
      worst =
          std::max(worst, L1Distance(views[i].histogram, views[j].histogram));
    }
  }
  return worst;
}

std::vector<GoodDescriptor> CanViews(SignRule rule, uint64_t seed) {
  Rng rng(seed);
  // The grasp benchmark's head camera, 0.75 m away and 50 degrees down.
  const Eigen::Vector3d eye(-0.5, -0.1, 0.55);
  GoodParams params;
  params.sign_rule = rule;
  std::vector<GoodDescriptor> out;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d base(rng.Uniform(-0.04, 0.04),
                               rng.Uniform(-0.04, 0.04), 0.0);
    const PointCloud view = CylinderView(
        0.033, 0.12, base, eye, Eigen::Vector3d(0.0, 0.0, 0.04), 0.001, rng);
    auto d = ComputeTableGood(view, Eigen::Vector3d::UnitZ(), params);
    KS_CHECK(d.ok()) << d.status().ToString();
    out.push_back(*std::move(d));
  }
  return out;
}

TEST(GoodSymmetricViewTest, UprightCylinderViewsStayCloseUnderNoiseAndMotion) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    const double spread = MaxPairwiseL1(CanViews(SignRule::kThirdMoment, seed));
    RecordProperty("spread_seed_" + std::to_string(seed),
                   std::to_string(spread));
    // Mirrored, these views are L1 2.6 apart; what is left (0.40 to 0.57
    // for these seeds) is the grid: the top cap's points all share one
    // height, and a change of view moves the centroid across bin edges.
    EXPECT_LT(spread, 0.7) << "seed " << seed;
  }
}

TEST(GoodSymmetricViewTest, TheXOnlyRuleFlipsOnTheSameViews) {
  // The reason for the rule: deciding the flip by X alone mirrors some of
  // these views. If this ever stops failing the X-only rule, the test above
  // no longer exercises the problem.
  double worst = 0.0;
  for (uint64_t seed : {1u, 2u, 3u}) {
    worst =
        std::max(worst, MaxPairwiseL1(CanViews(SignRule::kThirdMomentX, seed)));
  }
  EXPECT_GT(worst, 2.0);
}

TEST(GoodSymmetricViewTest, SkewedRuleKeepsRotationInvarianceOnAsymmetric) {
  // The rule is still a function of the points alone: an asymmetric object
  // turned about the normal gives the same descriptor.
  Rng rng(11);
  const PointCloud object = synthetic::SampleAsymmetric(4000, rng);
  auto base = ComputeTableGood(object, Eigen::Vector3d::UnitZ());
  ASSERT_OK(base);
  for (int i = 0; i < 20; ++i) {
    const double yaw = rng.Uniform(-M_PI, M_PI);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    auto turned = ComputeTableGood(
        synthetic::Transformed(object, R, Eigen::Vector3d(0.3, -0.2, 0.0)),
        Eigen::Vector3d::UnitZ());
    ASSERT_OK(turned);
    EXPECT_LT(L1Distance(base->histogram, turned->histogram), 1e-4);
  }
}

}  // namespace
}  // namespace engram::perception
