#include "perception/good.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace engram::perception {
namespace {

Status ValidateParams(const GoodParams& params) {
  if (params.bins < 1 || params.bins > kMaxGoodBins) {
    return InvalidArgumentError("bins must be in 1.." +
                                std::to_string(kMaxGoodBins) + ", got " +
                                std::to_string(params.bins));
  }
  if (!(params.sign_threshold >= 0.0) ||
      !std::isfinite(params.sign_threshold)) {
    return InvalidArgumentError("sign_threshold must be finite and >= 0");
  }
  if (!(params.support_margin >= 0.0) ||
      !std::isfinite(params.support_margin)) {
    return InvalidArgumentError("support_margin must be finite and >= 0");
  }
  return OkStatus();
}

// Centroid and covariance (1/N) of the finite points, in one pass; sums are
// taken relative to the first finite point so that far-away clouds (a sensor
// frame metres from the object) keep their precision.
struct Moments {
  size_t count = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

Moments ComputeMoments(const PointCloud& cloud) {
  Moments m;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  bool have_shift = false;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
  for (const Point& pf : cloud.points) {
    if (!IsFinite(pf)) continue;
    const Eigen::Vector3d p = pf;
    if (!have_shift) {
      shift = p;
      have_shift = true;
    }
    const Eigen::Vector3d d = p - shift;
    sum += d;
    sum_sq.noalias() += d * d.transpose();
    ++m.count;
  }
  if (m.count == 0) return m;
  const double n = static_cast<double>(m.count);
  const Eigen::Vector3d mean_d = sum / n;
  m.centroid = shift + mean_d;
  m.covariance = sum_sq / n - mean_d * mean_d.transpose();
  return m;
}

// Decides the sign of one axis from the coordinates along it.
struct AxisStats {
  double second_moment = 0.0;
  double third_moment = 0.0;
  size_t positive = 0;  // coordinates above +threshold
  size_t negative = 0;  // coordinates below -threshold
};

int CountSign(const AxisStats& s, size_t n) {
  // s_a = -1 if neg > pos and neg - pos >= N/10 (the published test).
  if (s.negative > s.positive && static_cast<double>(s.negative - s.positive) >=
                                     static_cast<double>(n) / 10.0) {
    return -1;
  }
  return 1;
}

int MomentSign(const AxisStats& s) { return s.third_moment < 0.0 ? -1 : 1; }

// Scale-free skewness sum(a^3) / (N sigma^3) of one axis (0 if it has no
// spread): comparable between axes of different extent.
double Skewness(const AxisStats& s, size_t n) {
  const double count = static_cast<double>(n);
  const double variance = s.second_moment / count;
  if (!(variance > 0.0)) return 0.0;
  return (s.third_moment / count) / (variance * std::sqrt(variance));
}

double Entropy(const double* m, int size) {
  double h = 0.0;
  for (int i = 0; i < size; ++i) {
    if (m[i] > 0.0) h -= m[i] * std::log2(m[i]);
  }
  return h;
}

// Variance of the flattened histogram seen as a distribution over 1..size.
double HistogramVariance(const double* m, int size) {
  double mu = 0.0;
  for (int i = 0; i < size; ++i) mu += (i + 1) * m[i];
  double var = 0.0;
  for (int i = 0; i < size; ++i) {
    const double d = (i + 1) - mu;
    var += d * d * m[i];
  }
  return var;
}

// The rotation from the cloud's frame to the local frame whose axes, in the
// cloud's frame, are x, y and z: they are its rows.
Eigen::Matrix3d AxesAsRows(const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                           const Eigen::Vector3d& z) {
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  return R;
}

// What the sign rules and the grid need of the points in the unsigned PCA
// frame, gathered in one pass. The points themselves are not kept: the
// binning pass recomputes R (p - origin), which is cheaper than the memory
// traffic of storing them for large clouds.
struct LocalPoints {
  const PointCloud* cloud = nullptr;
  Eigen::Vector3d lo, hi;
  std::array<AxisStats, 3> axis;
};

LocalPoints ToLocal(const PointCloud& cloud, const Eigen::Matrix3d& R,
                    const Eigen::Vector3d& origin, double threshold) {
  LocalPoints local;
  local.cloud = &cloud;
  local.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  local.hi = -local.lo;
  for (const Point& p : cloud.points) {
    if (!IsFinite(p)) continue;
    const Eigen::Vector3d q = R * (p - origin);
    local.lo = local.lo.cwiseMin(q);
    local.hi = local.hi.cwiseMax(q);
    for (size_t a = 0; a < 3; ++a) {
      const double v = q[static_cast<Eigen::Index>(a)];
      local.axis[a].second_moment += v * v;
      local.axis[a].third_moment += v * v * v;
      if (v > threshold) ++local.axis[a].positive;
      if (v < -threshold) ++local.axis[a].negative;
    }
  }
  return local;
}

// Bins the local points, flipped by `signs` (negation is exact, so this is
// bit-identical to projecting with the signed axes), and fills the
// descriptor. R (rows = unsigned axes) and origin give the frame.
StatusOr<GoodDescriptor> Describe(const LocalPoints& local,
                                  const std::array<int, 3>& signs,
                                  const Eigen::Matrix3d& R,
                                  const Eigen::Vector3d& origin,
                                  const GoodParams& params, bool reorder) {
  const int n = params.bins;
  GoodDescriptor d;
  d.bins = n;
  d.box_dimensions = local.hi - local.lo;
  const double largest = d.box_dimensions.maxCoeff();
  if (!(largest > 0.0)) {
    return InvalidArgumentError("all points are identical");
  }
  // The box centre does not depend on the signs.
  d.box_center = origin + R.transpose() * (0.5 * (local.lo + local.hi));
  Eigen::Matrix3d R_OW = R;
  for (size_t a = 0; a < 3; ++a) {
    R_OW.row(static_cast<Eigen::Index>(a)) *= static_cast<double>(signs[a]);
  }
  d.transform.setIdentity();
  d.transform.topLeftCorner<3, 3>() = R_OW;
  d.transform.topRightCorner<3, 1>() = -R_OW * origin;

  const double support = largest + params.support_margin;
  const double half = support / 2.0;
  const double inv_cell = n / support;
  const double sx = signs[0], sy = signs[1], sz = signs[2];
  const int plane = n * n;
  std::vector<double> h(static_cast<size_t>(3 * plane), 0.0);
  double* yoz = h.data();
  double* xoz = h.data() + plane;
  double* xoy = h.data() + 2 * plane;
  for (const Point& p : local.cloud->points) {
    if (!IsFinite(p)) continue;
    const Eigen::Vector3d q = R * (p - origin);
    // trunc((v + L/2) / (L/n)); coordinates outside [-L/2, L/2) are dropped.
    const double fx = (sx * q.x() + half) * inv_cell;
    const double fy = (sy * q.y() + half) * inv_cell;
    const double fz = (sz * q.z() + half) * inv_cell;
    if (!(fx >= 0.0 && fx < n && fy >= 0.0 && fy < n && fz >= 0.0 && fz < n))
      continue;
    const int ix = static_cast<int>(fx);
    const int iy = static_cast<int>(fy);
    const int iz = static_cast<int>(fz);
    yoz[iy * n + iz] += 1.0;
    xoz[ix * n + iz] += 1.0;
    xoy[ix * n + iy] += 1.0;
    ++d.points_used;
  }
  for (int p = 0; p < 3; ++p) {
    double* m = h.data() + p * plane;
    double total = 0.0;
    for (int i = 0; i < plane; ++i) total += m[i];
    if (total > 0.0) {
      for (int i = 0; i < plane; ++i) m[i] /= total;
    }
  }
  std::array<int, 3> order{0, 1, 2};
  if (reorder) {
    std::array<double, 3> entropy{}, variance{};
    for (size_t p = 0; p < 3; ++p) {
      const double* m = h.data() + static_cast<int>(p) * plane;
      entropy[p] = Entropy(m, plane);
      variance[p] = HistogramVariance(m, plane);
    }
    size_t first = 0;
    for (size_t p = 1; p < 3; ++p) {
      if (entropy[p] > entropy[first]) first = p;
    }
    std::array<size_t, 2> rest{};
    size_t k = 0;
    for (size_t p = 0; p < 3; ++p) {
      if (p != first) rest[k++] = p;
    }
    if (variance[rest[1]] < variance[rest[0]]) std::swap(rest[0], rest[1]);
    order = {static_cast<int>(first), static_cast<int>(rest[0]),
             static_cast<int>(rest[1])};
  }
  d.histogram.resize(static_cast<size_t>(3 * plane));
  for (size_t slot = 0; slot < 3; ++slot) {
    d.projection_order[slot] = static_cast<Projection>(order[slot]);
    const double* m = h.data() + order[slot] * plane;
    float* out = d.histogram.data() + static_cast<int>(slot) * plane;
    for (int i = 0; i < plane; ++i) out[i] = static_cast<float>(m[i]);
  }
  return d;
}

}  // namespace

StatusOr<SignRule> ParseSignRule(std::string_view name) {
  if (name == "third_moment") return SignRule::kThirdMoment;
  if (name == "third_moment_x") return SignRule::kThirdMomentX;
  if (name == "per_axis_count") return SignRule::kPerAxisCount;
  if (name == "published") return SignRule::kPublished;
  return InvalidArgumentError(
      "sign rule must be third_moment, third_moment_x, per_axis_count or "
      "published, got '" +
      std::string(name) + "'");
}

std::string_view SignRuleName(SignRule rule) {
  switch (rule) {
    case SignRule::kThirdMoment:
      return "third_moment";
    case SignRule::kThirdMomentX:
      return "third_moment_x";
    case SignRule::kPerAxisCount:
      return "per_axis_count";
    case SignRule::kPublished:
      return "published";
  }
  return "third_moment";
}

std::string_view ProjectionName(Projection projection) {
  switch (projection) {
    case Projection::kYoZ:
      return "YoZ";
    case Projection::kXoZ:
      return "XoZ";
    case Projection::kXoY:
      return "XoY";
  }
  return "YoZ";
}

StatusOr<GoodDescriptor> ComputeGood(const PointCloud& cloud,
                                     const GoodParams& params) {
  RETURN_IF_ERROR(ValidateParams(params));
  const Moments m = ComputeMoments(cloud);
  if (m.count < 3) {
    return InvalidArgumentError("GOOD needs at least 3 finite points, got " +
                                std::to_string(m.count));
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(m.covariance);
  if (solver.info() != Eigen::Success) {
    return InvalidArgumentError("covariance eigen-decomposition failed");
  }
  // Ascending eigenvalues: column 2 has the largest variance.
  const Eigen::Vector3d x = solver.eigenvectors().col(2);
  const Eigen::Vector3d y = solver.eigenvectors().col(1);
  const Eigen::Vector3d z = x.cross(y);

  const Eigen::Matrix3d R = AxesAsRows(x, y, z);
  const LocalPoints local =
      ToLocal(cloud, R, m.centroid, params.sign_threshold);
  int s_x = 1, s_y = 1, s_z = 1;
  switch (params.sign_rule) {
    case SignRule::kThirdMoment:
    case SignRule::kThirdMomentX:
      s_x = MomentSign(local.axis[0]);
      s_y = MomentSign(local.axis[1]);
      s_z = s_x * s_y;
      break;
    case SignRule::kPerAxisCount:
      s_x = CountSign(local.axis[0], m.count);
      s_y = CountSign(local.axis[1], m.count);
      s_z = s_x * s_y;
      break;
    case SignRule::kPublished:
      s_x = s_y =
          CountSign(local.axis[0], m.count) * CountSign(local.axis[1], m.count);
      s_z = 1;
      break;
  }
  return Describe(local, {s_x, s_y, s_z}, R, m.centroid, params,
                  /*reorder=*/true);
}

StatusOr<GoodDescriptor> ComputeTableGood(const PointCloud& cloud,
                                          const Eigen::Vector3d& table_normal,
                                          const GoodParams& params) {
  RETURN_IF_ERROR(ValidateParams(params));
  const double norm = table_normal.norm();
  if (!std::isfinite(norm) || norm < 1e-9) {
    return InvalidArgumentError("table normal must be finite and non-zero");
  }
  const Eigen::Vector3d z = table_normal / norm;
  const Moments m = ComputeMoments(cloud);
  if (m.count < 3) {
    return InvalidArgumentError(
        "table-frame GOOD needs at least 3 finite points, got " +
        std::to_string(m.count));
  }
  // Any orthonormal basis (u, v) of the table plane; the 2-D PCA below makes
  // the result independent of the choice.
  const Eigen::Vector3d helper = std::abs(z.x()) < 0.9
                                     ? Eigen::Vector3d::UnitX()
                                     : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = z.cross(helper).normalized();
  const Eigen::Vector3d v = z.cross(u);
  Eigen::Matrix<double, 3, 2> basis;
  basis << u, v;
  const Eigen::Matrix2d cov2 = basis.transpose() * m.covariance * basis;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(cov2);
  if (solver.info() != Eigen::Success) {
    return InvalidArgumentError("covariance eigen-decomposition failed");
  }
  const Eigen::Vector3d x = (basis * solver.eigenvectors().col(1)).normalized();
  const Eigen::Vector3d y = z.cross(x);
  const Eigen::Matrix3d R = AxesAsRows(x, y, z);
  const LocalPoints local =
      ToLocal(cloud, R, m.centroid, params.sign_threshold);
  // Flipping X flips Y = Z x X with it; Z is the table normal, never flipped.
  // One flip for two axes: kThirdMoment lets the more skewed axis decide, so
  // that an axis along which the view is (nearly) mirror-symmetric, whose
  // third moment is noise, never does. Ties (both skewnesses equal in size)
  // go to X.
  int s_x = 1;
  switch (params.sign_rule) {
    case SignRule::kThirdMoment: {
      const double skew_x = Skewness(local.axis[0], m.count);
      const double skew_y = Skewness(local.axis[1], m.count);
      s_x = std::abs(skew_y) > std::abs(skew_x) ? MomentSign(local.axis[1])
                                                : MomentSign(local.axis[0]);
      break;
    }
    case SignRule::kThirdMomentX:
      s_x = MomentSign(local.axis[0]);
      break;
    case SignRule::kPerAxisCount:
    case SignRule::kPublished:
      s_x = CountSign(local.axis[0], m.count);
      break;
  }
  return Describe(local, {s_x, s_x, 1}, R, m.centroid, params,
                  /*reorder=*/false);
}

double L1Distance(const std::vector<float>& a, const std::vector<float>& b) {
  KS_CHECK(a.size() == b.size()) << a.size() << " vs " << b.size();
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    sum += std::abs(static_cast<double>(a[i]) - static_cast<double>(b[i]));
  }
  return sum;
}

}  // namespace engram::perception
