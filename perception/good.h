// GOOD: the Global Orthographic Object Descriptor (Kasaei et al., Pattern
// Recognition Letters 2016), and its table-frame variant for affordances.
//
// GOOD puts a local reference frame on an object view (PCA, with the sign of
// each axis disambiguated), projects the points onto the frame's three
// planes, and concatenates the three normalised n x n occupancy histograms.
// It is one pass over the points plus a 3x3 eigen-solve. The rules are
// docs/design.md sections 2 and 3; docs/descriptors.md says where engram
// departs from the published code and why.
//
// All functions are pure and thread-safe.
#ifndef ENGRAM_PERCEPTION_GOOD_H_
#define ENGRAM_PERCEPTION_GOOD_H_

#include <Eigen/Core>
#include <array>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::perception {

/// How the arbitrary sign of each principal axis is fixed.
enum class SignRule {
  /// s_a = sign of the third moment sum(a^3), for a = x and y; z follows so
  /// that the frame stays right-handed. engram's default: decisive unless the
  /// distribution along the axis is mirror-symmetric. In the table frame
  /// (where X and Y flip together) the flip is decided by the third moment
  /// of whichever of X and Y is more skewed (larger |sum(a^3)| / (N
  /// sigma_a^3)), so a view that is mirror-symmetric along X but one-sided
  /// along Y (the visible half of an upright cylinder) is signed by Y.
  kThirdMoment,
  /// Table frame only: the third moment of X alone (GOOD's sign test on X,
  /// unstable on views that are mirror-symmetric along X);
  /// in the object frame the same as kThirdMoment. Kept for comparison.
  kThirdMomentX,
  /// s_a = -1 iff #{a < -t} > #{a > t} by at least N/10, per axis (x and y;
  /// z follows).
  kPerAxisCount,
  /// The published code: the count test's s_x * s_y applied to both x and y,
  /// z never signed. Kept for comparison; not rotation invariant.
  kPublished,
};

/// Parses "third_moment", "third_moment_x", "per_axis_count" or
/// "published".
StatusOr<SignRule> ParseSignRule(std::string_view name);
std::string_view SignRuleName(SignRule rule);

/// The most bins per side GOOD accepts: GoodParams::bins is in
/// 1..kMaxGoodBins (3 * 100^2 = 30000 values). Every check of a bin count (a
/// --bins flag, a stored good.bins setting, ComputeGood) uses this one.
inline constexpr int kMaxGoodBins = 100;

struct GoodParams {
  /// Bins per side of each projection; the descriptor has 3 * bins^2 values.
  int bins = 15;
  SignRule sign_rule = SignRule::kThirdMoment;
  /// Dead band of the count-based sign tests, metres.
  double sign_threshold = 0.0015;
  /// Added to the largest box side to get the support length, metres.
  double support_margin = 0.02;
};

/// Which plane each slot of the descriptor holds.
enum class Projection { kYoZ = 0, kXoZ = 1, kXoY = 2 };
std::string_view ProjectionName(Projection projection);

struct GoodDescriptor {
  /// 3 * bins^2 values: three row-major bins x bins histograms, each summing
  /// to 1 (or all zero if no point fell in it).
  std::vector<float> histogram;
  /// X_OW: maps a point from the input frame into the object frame
  /// (p_O = X_OW * p_W). Its inverse X_WO is the object's pose.
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  /// Extent of the points along the object frame's x, y, z, metres.
  Eigen::Vector3d box_dimensions = Eigen::Vector3d::Zero();
  /// Centre of that box, in the input frame.
  Eigen::Vector3d box_center = Eigen::Vector3d::Zero();
  /// The projection in each slot of `histogram`, in order.
  std::array<Projection, 3> projection_order{Projection::kYoZ, Projection::kXoZ,
                                             Projection::kXoY};
  /// Points that fell inside the grid (the others are dropped, as published).
  size_t points_used = 0;
  int bins = 15;
};

/// Computes GOOD of `cloud` in its own PCA frame (the category path).
/// Non-finite points are ignored. Returns InvalidArgument if fewer than 3
/// finite points remain, if all of them coincide, or if params are invalid
/// (bins outside 1..100, negative threshold or margin).
StatusOr<GoodDescriptor> ComputeGood(const PointCloud& cloud,
                                     const GoodParams& params = {});

/// Computes table-frame GOOD (the affordance path): Z = `table_normal`
/// (normalised; it must point away from the table), X = the largest-variance
/// direction of the points projected onto the table plane, signed by
/// `params.sign_rule` (kThirdMoment: the more skewed of X and Y decides the
/// joint flip of X and Y; the other rules: X alone), Y = Z x X; projections
/// in the fixed order
/// YoZ, XoZ, XoY. Invariant to rotation about the normal and to translation;
/// changes when the object is toppled. Errors as ComputeGood, and
/// InvalidArgument for a zero or non-finite normal.
StatusOr<GoodDescriptor> ComputeTableGood(const PointCloud& cloud,
                                          const Eigen::Vector3d& table_normal,
                                          const GoodParams& params = {});

/// Sum of absolute differences, the distance the tests speak of.
/// @pre a.size() == b.size().
double L1Distance(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_GOOD_H_
