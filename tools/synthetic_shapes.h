// Seeded synthetic object clouds: the data every test can generate itself.
//
// Points are sampled uniformly over the surface of simple solids (boxes,
// cylinders, an asymmetric composite), in the object's own frame with z up
// and the base on z = 0. The richer generator of `engram datagen` (ray-cast
// partial views with sensor noise) builds on these. Deterministic for a seed.
#ifndef ENGRAM_TOOLS_SYNTHETIC_SHAPES_H_
#define ENGRAM_TOOLS_SYNTHETIC_SHAPES_H_

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/random.h"
#include "perception/point_cloud.h"

namespace engram::synthetic {

using perception::PointCloud;

/// Surface of an axis-aligned box with sides `dims`, base centred at the
/// origin.
PointCloud SampleBox(const Eigen::Vector3d& dims, int points, Rng& rng);

/// Surface of a cylinder (side, and the caps unless `open_top`).
PointCloud SampleCylinder(double radius, double height, int points, Rng& rng,
                          bool open_top = false);

/// A clearly asymmetric object (a box with a step, a cylinder stub off
/// centre and a fin), with three distinct principal variances and skewed
/// along every axis: the shape on which invariance tests are meaningful.
PointCloud SampleAsymmetric(int points, Rng& rng, double scale = 1.0);

/// A mug: open cylinder with a bottom and a handle on +x.
PointCloud SampleMug(double radius, double height, int points, Rng& rng);

/// Only the points whose outward direction (from the object's vertical
/// axis) faces `eye`: a cheap partial view for tests.
PointCloud FacingPoints(const PointCloud& cloud, const Eigen::Vector3d& eye);

/// p -> R p + t for every point.
PointCloud Transformed(const PointCloud& cloud, const Eigen::Matrix3d& R,
                       const Eigen::Vector3d& t);

/// A rotation drawn uniformly (unit quaternion from four normals).
Eigen::Matrix3d RandomRotation(Rng& rng);

/// Gaussian noise of `sigma` metres on every coordinate.
PointCloud WithNoise(const PointCloud& cloud, double sigma, Rng& rng);

}  // namespace engram::synthetic

#endif  // ENGRAM_TOOLS_SYNTHETIC_SHAPES_H_
