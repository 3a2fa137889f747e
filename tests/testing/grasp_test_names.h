// The names the grasp-memory suites (tests/models/grasp_*_test.cc) all use:
// the hand-written gripper pose, the status matcher, the cloud and pose
// types and the world's up axis (the table normal of every scene they
// build). Declared in engram::models so that each suite writes them bare.
// Only tests include this. Constants only; thread-safe.
#ifndef ENGRAM_TESTS_TESTING_GRASP_TEST_NAMES_H_
#define ENGRAM_TESTS_TESTING_GRASP_TEST_NAMES_H_

#include <Eigen/Core>

#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "tests/testing/gripper_pose.h"
#include "tests/testing/status_matchers.h"

namespace engram::models {

using ::engram::testing::Gripper;
using ::engram::testing::StatusIs;
using perception::PointCloud;
using perception::Pose;

/// The world's up axis: the normal of the table at z = 0.
inline const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

}  // namespace engram::models

#endif  // ENGRAM_TESTS_TESTING_GRASP_TEST_NAMES_H_
