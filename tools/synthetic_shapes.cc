#include "tools/synthetic_shapes.h"

#include <cmath>
#include <vector>

namespace engram::synthetic {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Part {
  double area;
  // Samples one point on the part from two uniforms.
  Eigen::Vector3d (*sample)(const double* params, double u, double v, double w);
  double params[8];
};

// Box face sampling: params = lo(3), hi(3).
Eigen::Vector3d SampleBoxSurface(const double* p, double u, double v,
                                 double w) {
  const Eigen::Vector3d lo(p[0], p[1], p[2]), hi(p[3], p[4], p[5]);
  const Eigen::Vector3d d = hi - lo;
  const double ax = d.y() * d.z(), ay = d.x() * d.z(), az = d.x() * d.y();
  const double total = 2 * (ax + ay + az);
  double pick = w * total;
  Eigen::Vector3d q;
  int axis = 0;
  bool high = false;
  const double areas[3] = {ax, ay, az};
  for (axis = 0; axis < 3; ++axis) {
    if (pick < areas[axis]) {
      high = false;
      break;
    }
    pick -= areas[axis];
    if (pick < areas[axis]) {
      high = true;
      break;
    }
    pick -= areas[axis];
  }
  if (axis == 3) {
    axis = 2;
    high = true;
  }
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  q[axis] = high ? hi[axis] : lo[axis];
  q[a1] = lo[a1] + u * d[a1];
  q[a2] = lo[a2] + v * d[a2];
  return q;
}

// Cylinder: params = cx, cy, z0, radius, height, caps (0/1/2 = none, both,
// bottom only).
Eigen::Vector3d SampleCylinderSurface(const double* p, double u, double v,
                                      double w) {
  const double r = p[3], h = p[4];
  const int caps = static_cast<int>(p[5]);
  const double side = 2 * kPi * r * h, cap = kPi * r * r;
  const double total = side + (caps == 1 ? 2 * cap : caps == 2 ? cap : 0.0);
  const double pick = w * total;
  if (pick < side) {
    const double t = 2 * kPi * u;
    return {p[0] + r * std::cos(t), p[1] + r * std::sin(t), p[2] + v * h};
  }
  const double rr = r * std::sqrt(u), t = 2 * kPi * v;
  const bool top = caps == 1 && pick >= side + cap;
  return {p[0] + rr * std::cos(t), p[1] + rr * std::sin(t),
          p[2] + (top ? h : 0.0)};
}

Part BoxPart(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = hi - lo;
  Part part{2 * (d.x() * d.y() + d.y() * d.z() + d.x() * d.z()),
            &SampleBoxSurface,
            {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), 0, 0}};
  return part;
}

Part CylinderPart(double cx, double cy, double z0, double r, double h,
                  int caps) {
  const double cap = kPi * r * r;
  Part part{2 * kPi * r * h + (caps == 1   ? 2 * cap
                               : caps == 2 ? cap
                                           : 0.0),
            &SampleCylinderSurface,
            {cx, cy, z0, r, h, static_cast<double>(caps), 0, 0}};
  return part;
}

PointCloud SampleParts(const std::vector<Part>& parts, int points, Rng& rng) {
  double total = 0;
  for (const Part& part : parts) total += part.area;
  PointCloud cloud;
  cloud.points.reserve(static_cast<size_t>(points));
  for (int i = 0; i < points; ++i) {
    double pick = rng.Uniform() * total;
    size_t k = 0;
    while (k + 1 < parts.size() && pick >= parts[k].area) {
      pick -= parts[k].area;
      ++k;
    }
    const double u = rng.Uniform(), v = rng.Uniform(), w = rng.Uniform();
    cloud.points.push_back(parts[k].sample(parts[k].params, u, v, w));
  }
  cloud.width = static_cast<uint32_t>(cloud.points.size());
  return cloud;
}

}  // namespace

PointCloud SampleBox(const Eigen::Vector3d& dims, int points, Rng& rng) {
  return SampleParts({BoxPart({-dims.x() / 2, -dims.y() / 2, 0},
                              {dims.x() / 2, dims.y() / 2, dims.z()})},
                     points, rng);
}

PointCloud SampleCylinder(double radius, double height, int points, Rng& rng,
                          bool open_top) {
  return SampleParts({CylinderPart(0, 0, 0, radius, height, open_top ? 2 : 1)},
                     points, rng);
}

PointCloud SampleAsymmetric(int points, Rng& rng, double scale) {
  const double s = scale;
  return SampleParts(
      {BoxPart({-0.08 * s, -0.03 * s, 0}, {0.08 * s, 0.03 * s, 0.04 * s}),
       BoxPart({0.02 * s, -0.03 * s, 0.04 * s}, {0.08 * s, 0.01 * s, 0.09 * s}),
       CylinderPart(-0.05 * s, 0.0, 0.04 * s, 0.015 * s, 0.03 * s, 1),
       BoxPart({0.03 * s, 0.03 * s, 0}, {0.08 * s, 0.09 * s, 0.015 * s})},
      points, rng);
}

PointCloud SampleMug(double radius, double height, int points, Rng& rng) {
  std::vector<Part> parts = {CylinderPart(0, 0, 0, radius, height, 2)};
  // Handle: a thin box loop on +x.
  const double t = 0.2 * radius, reach = 0.6 * radius;
  parts.push_back(BoxPart({radius, -t / 2, 0.2 * height},
                          {radius + reach, t / 2, 0.2 * height + t}));
  parts.push_back(BoxPart({radius, -t / 2, 0.8 * height - t},
                          {radius + reach, t / 2, 0.8 * height}));
  parts.push_back(BoxPart({radius + reach - t, -t / 2, 0.2 * height},
                          {radius + reach, t / 2, 0.8 * height}));
  return SampleParts(parts, points, rng);
}

PointCloud FacingPoints(const PointCloud& cloud, const Eigen::Vector3d& eye) {
  PointCloud out;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    Eigen::Vector3d outward(p.x(), p.y(), 0.0);
    if (outward.norm() < 1e-9) outward = Eigen::Vector3d::UnitZ();
    if (outward.dot(eye - p) > 0) {
      out.points.push_back(cloud.points[i]);
      if (cloud.has_colors()) out.colors.push_back(cloud.colors[i]);
    }
  }
  out.width = static_cast<uint32_t>(out.points.size());
  return out;
}

PointCloud Transformed(const PointCloud& cloud, const Eigen::Matrix3d& R,
                       const Eigen::Vector3d& t) {
  PointCloud out = cloud;
  for (auto& p : out.points) p = R * p + t;
  return out;
}

Eigen::Matrix3d RandomRotation(Rng& rng) {
  Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  q.normalize();
  return q.toRotationMatrix();
}

PointCloud WithNoise(const PointCloud& cloud, double sigma, Rng& rng) {
  PointCloud out = cloud;
  for (auto& p : out.points) {
    p += sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  }
  return out;
}

}  // namespace engram::synthetic
