#include "tools/grasp_bench/grasp_sim.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "tests/testing/shared_data.h"
#include "tests/testing/status_matchers.h"
#include "tools/grasp_bench/bench_object.h"
#include "tools/grasp_bench/demonstration.h"

namespace engram::grasp_bench {
namespace {

using Eigen::Vector3d;
using ::engram::testing::StatusIs;
using perception::Pose;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

BenchObject ObjectNamed(const std::string& name) {
  for (const BenchObject& o : GeneratedObjects()) {
    if (o.name == name) return o;
  }
  ADD_FAILURE() << "no generated object " << name;
  return GeneratedObjects().front();
}

std::unique_ptr<GraspSimulator> OnTable(const std::string& name,
                                        const Pose& X_WO = {}) {
  auto sim = GraspSimulator::Create(ObjectNamed(name));
  KS_CHECK(sim.ok()) << sim.status().ToString();
  auto placed = (*sim)->PlaceObject(X_WO);
  KS_CHECK(placed.ok()) << placed.status().ToString();
  return std::move(*sim);
}

// A soda can (radius 3.3 cm, 12.2 cm tall) standing at the table centre.
std::unique_ptr<GraspSimulator> CanOnTable() { return OnTable("soda_can"); }

// From the arm's side (-x), closing along y, through the can's axis at half
// its height: the grasp a person would show.
Pose GoodSideGrasp() {
  return GripperPose({0.0, 0.0, 0.06}, Vector3d::UnitX(), Vector3d::UnitY());
}

Pose TopDown(const Vector3d& p_WG) {
  return GripperPose(p_WG, -Vector3d::UnitZ(), Vector3d::UnitY());
}

// The simulator can tell grasps apart: a grasp known to be good succeeds...
TEST(GraspSimTest, KnownGoodGraspSucceeds) {
  auto sim = CanOnTable();
  auto run = sim->ExecuteGrasp(GoodSideGrasp());
  ASSERT_OK(run);
  EXPECT_EQ(run->outcome, GraspOutcome::kSuccess) << run->detail;
  EXPECT_TRUE(run->held_after_close);
  // Lifted by the commanded 10 cm (within 1 cm of compliance).
  EXPECT_NEAR(run->object_rise, 0.10, 0.01);
  // The pads rest on the can: 6.6 cm apart, less than a millimetre of
  // contact penetration on each side.
  EXPECT_NEAR(run->final_opening, 0.066, 0.002);
  EXPECT_LT(run->max_table_force, 1.0);
}

TEST(GraspSimTest, KnownGoodTopGraspSucceeds) {
  auto sim = CanOnTable();
  auto run = sim->ExecuteGrasp(TopDown({0.0, 0.0, 0.10}));
  ASSERT_OK(run);
  EXPECT_EQ(run->outcome, GraspOutcome::kSuccess) << run->detail;
}

// ...and one known to be bad fails: fingers closing on air,
TEST(GraspSimTest, ClosingOnAirIsMissed) {
  auto sim = CanOnTable();
  auto run = sim->ExecuteGrasp(TopDown({0.0, 0.2, 0.06}));
  ASSERT_OK(run);
  EXPECT_EQ(run->outcome, GraspOutcome::kMissed);
  EXPECT_EQ(run->detail, "closed on air");
  EXPECT_FALSE(run->held_after_close);
  EXPECT_NEAR(run->final_opening, 0.0, 0.002);
  EXPECT_NEAR(run->object_rise, 0.0, 1e-3);
}

// or driving into the table.
TEST(GraspSimTest, GraspIntoTheTableIsACollision) {
  auto sim = CanOnTable();
  auto run = sim->ExecuteGrasp(TopDown({0.15, 0.0, -0.01}));
  ASSERT_OK(run);
  EXPECT_EQ(run->outcome, GraspOutcome::kCollision);
  EXPECT_THAT(run->detail, HasSubstr("table"));
  EXPECT_GT(run->max_table_force, GraspMotion().table_force_limit);
}

// A grasp just off the side of the can: one pad lands on it and the can is
// pushed, not held.
TEST(GraspSimTest, OffCentreSideGraspFails) {
  auto sim = CanOnTable();
  auto run = sim->ExecuteGrasp(
      GripperPose({0.0, 0.07, 0.06}, Vector3d::UnitX(), Vector3d::UnitY()));
  ASSERT_OK(run);
  EXPECT_NE(run->outcome, GraspOutcome::kSuccess) << run->detail;
}

TEST(GraspSimTest, SameGraspSameOutcome) {
  auto a = CanOnTable();
  auto b = CanOnTable();
  const Pose grasp =
      GripperPose({0.01, 0.005, 0.05}, Vector3d(1.0, 0.2, 0.0).normalized(),
                  Vector3d::UnitY());
  auto first = a->ExecuteGrasp(grasp);
  auto again = a->ExecuteGrasp(grasp);
  auto other = b->ExecuteGrasp(grasp);
  ASSERT_OK(first);
  ASSERT_OK(again);
  ASSERT_OK(other);
  for (const GraspExecution* r : {&*again, &*other}) {
    EXPECT_EQ(r->outcome, first->outcome);
    EXPECT_EQ(r->object_rise, first->object_rise);
    EXPECT_EQ(r->final_opening, first->final_opening);
    EXPECT_EQ(r->max_table_force, first->max_table_force);
  }
}

TEST(GraspSimTest, ApproachFromUnderTheTableIsUnreachable) {
  auto sim = CanOnTable();
  auto run = sim->ExecuteGrasp(GripperPose(
      {0.0, 0.0, 0.06}, Vector3d(0.0, 0.0, 1.0), Vector3d::UnitY()));
  ASSERT_OK(run);
  EXPECT_EQ(run->outcome, GraspOutcome::kUnreachable);
  EXPECT_THAT(run->detail, HasSubstr("under the table"));
}

TEST(GraspSimTest, OutOfReachIsUnreachable) {
  auto sim = CanOnTable();
  auto run = sim->ExecuteGrasp(TopDown({0.8, 0.0, 0.1}));
  ASSERT_OK(run);
  EXPECT_EQ(run->outcome, GraspOutcome::kUnreachable);
  EXPECT_THAT(run->detail, HasSubstr("reach"));
}

TEST(GraspSimTest, PreGraspInsideTheObjectIsUnreachable) {
  // A side grasp at a plate's centre starts 10 cm back: inside its rim.
  auto sim = OnTable("plate");
  auto run = sim->ExecuteGrasp(
      GripperPose({0.0, 0.0, 0.015}, Vector3d::UnitX(), Vector3d::UnitY()));
  ASSERT_OK(run);
  EXPECT_EQ(run->outcome, GraspOutcome::kUnreachable);
  EXPECT_THAT(run->detail, HasSubstr("pre-grasp"));
}

TEST(GraspSimTest, CanHasUprightAndLyingStablePoses) {
  auto sim = GraspSimulator::Create(ObjectNamed("soda_can"));
  ASSERT_OK(sim);
  auto poses = (*sim)->FindStablePoses();
  ASSERT_OK(poses);
  ASSERT_EQ(poses->size(), 2u);
  EXPECT_EQ((*poses)[0].name, "upright");
  EXPECT_NEAR((*poses)[0].X_WO.position.z(), 0.0, 1e-3);
  EXPECT_EQ((*poses)[1].name, "lying");
  // Lying: the axis is horizontal, the body origin (on the axis) one
  // radius up.
  const Vector3d axis = (*poses)[1].X_WO.orientation * Vector3d::UnitZ();
  EXPECT_NEAR(axis.z(), 0.0, 0.02);
  EXPECT_NEAR((*poses)[1].X_WO.position.z(), 0.033, 1e-3);
}

TEST(GraspSimTest, PlacedObjectRestsOnTheTable) {
  Pose X_WO;
  X_WO.position = Vector3d(0.03, -0.02, 0.2);  // dropped onto the table
  X_WO.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vector3d::UnitZ()));
  auto sim = OnTable("juice_box", X_WO);
  const Pose rest = sim->ObjectPose();
  EXPECT_NEAR(rest.position.x(), 0.03, 1e-3);
  EXPECT_NEAR(rest.position.y(), -0.02, 1e-3);
  EXPECT_NEAR(rest.position.z(), 0.0, 1e-3);
  EXPECT_LT(perception::AngleBetween(rest.orientation, X_WO.orientation), 0.01);
}

datagen::DepthCameraParams Camera() { return datagen::DepthCameraParams{}; }
Eigen::Isometry3d HeadCamera() {
  return datagen::LookAt({-0.5, -0.1, 0.55}, {0.0, 0.0, 0.04});
}

TEST(GraspSimTest, ViewShowsTheFacingSideOfTheObjectOnly) {
  auto sim = CanOnTable();
  Rng rng(7);
  auto view = sim->RenderView(Camera(), HeadCamera(), rng);
  ASSERT_OK(view);
  EXPECT_GT(view->size(), 2000u);
  for (const Vector3d& p : view->points) {
    // On the can (radius 3.3 cm, height 12.2 cm) within the sensor noise
    // (1.6e-3 z^2 at 0.75 m is under 1 mm; quantisation adds about as
    // much).
    EXPECT_LT(std::hypot(p.x(), p.y()), 0.033 + 0.004);
    EXPECT_GT(p.z(), -0.004);
    EXPECT_LT(p.z(), 0.122 + 0.004);
    // The camera is on the -x side: the far half of the side is hidden.
    if (p.z() < 0.12) {
      EXPECT_LT(p.x(), 0.012);
    }
  }
}

TEST(GraspSimTest, ViewIsDeterministicForTheSeed) {
  auto sim = CanOnTable();
  Rng a(3), b(3), c(4);
  auto first = sim->RenderView(Camera(), HeadCamera(), a);
  auto again = sim->RenderView(Camera(), HeadCamera(), b);
  auto other = sim->RenderView(Camera(), HeadCamera(), c);
  ASSERT_OK(first);
  ASSERT_OK(again);
  ASSERT_OK(other);
  EXPECT_EQ(first->points, again->points);
  EXPECT_NE(first->points, other->points);
}

TEST(GraspSimTest, ViewWithTableLabelsTablePoints) {
  auto sim = CanOnTable();
  Rng rng(1);
  datagen::DepthCameraParams small;
  small.width = 160;
  small.height = 120;
  small.fx = small.fy = 131.25;
  small.cx = 79.5;
  small.cy = 59.5;
  auto view = sim->RenderView(small, HeadCamera(), rng, /*with_table=*/true);
  ASSERT_OK(view);
  ASSERT_EQ(view->labels.size(), view->size());
  size_t table = 0;
  for (size_t i = 0; i < view->size(); ++i) {
    if (view->labels[i] == 0) {
      ++table;
      EXPECT_NEAR(view->points[i].z(), 0.0, 0.01);
    }
  }
  EXPECT_GT(table, view->size() / 2);
}

TEST(GraspSimTest, BadInputsAreInvalidArgument) {
  auto sim = CanOnTable();
  Pose bad;
  bad.orientation.coeffs() << 0.0, 0.0, 0.0, 2.0;
  EXPECT_THAT(sim->ExecuteGrasp(bad),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("X_WG")));
  GraspMotion motion;
  motion.lift_time = -1.0;
  EXPECT_THAT(sim->ExecuteGrasp(GoodSideGrasp(), motion),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("lift_time")));
  datagen::DepthCameraParams camera;
  camera.fx = 0.0;
  Rng rng(1);
  EXPECT_THAT(sim->RenderView(camera, HeadCamera(), rng),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("fx")));
  EXPECT_THAT(sim->PlaceObject(bad),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("X_WO")));

  BenchObject object = ObjectNamed("soda_can");
  object.parts[0].size.x() = -1.0;
  EXPECT_THAT(
      GraspSimulator::Create(object),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("parts[0].size")));
  SceneParams params;
  params.gripper.max_opening = 0.0;
  EXPECT_THAT(GraspSimulator::Create(ObjectNamed("soda_can"), params),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("max_opening")));
  params = SceneParams{};
  params.contact_timeconst = 0.001;
  EXPECT_THAT(
      GraspSimulator::Create(ObjectNamed("soda_can"), params),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("contact_timeconst")));
}

TEST(GraspSimTest, DegenerateHullIsReportedNotCrashed) {
  BenchObject object = ObjectNamed("soda_can");
  CollisionPart flat;
  flat.shape = PartShape::kConvexHull;
  flat.hull_vertices_O = {
      {0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0.01, 0.01, 0}};  // no volume
  object.parts.push_back(flat);
  EXPECT_THAT(GraspSimulator::Create(object),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("parts[1].hull_vertices_O are (nearly) "
                                 "coplanar")));
}

TEST(BenchObjectTest, GeneratedObjectsAreValidAndCompile) {
  const std::vector<BenchObject> objects = GeneratedObjects();
  ASSERT_EQ(objects.size(), 24u);
  for (size_t i = 0; i < objects.size(); ++i) {
    EXPECT_EQ(objects[i].number, static_cast<int>(i) + 1);
    EXPECT_OK(ValidateObject(objects[i]));
    EXPECT_OK(GraspSimulator::Create(objects[i]).status()) << objects[i].name;
  }
}

TEST(BenchObjectTest, BoundsOfACan) {
  const Eigen::AlignedBox3d box = PartBounds(ObjectNamed("soda_can"));
  EXPECT_NEAR(box.min().z(), 0.0, 1e-12);
  EXPECT_NEAR(box.max().z(), 0.122, 1e-12);
  EXPECT_NEAR(box.max().x(), 0.033, 1e-12);
}

TEST(BenchObjectTest, YcbObjectLoadsItsConvexParts) {
  SKIP_WITHOUT_SHARED_DATA(dir, "meshes/ycb/YcbBanana");
  auto banana = LoadYcbObject(dir, 33);
  ASSERT_OK(banana);
  EXPECT_EQ(banana->number, 33);
  EXPECT_EQ(banana->name, "YcbBanana");
  EXPECT_EQ(banana->source, "ycb");
  EXPECT_EQ(banana->parts.size(), 6u);  // the V-HACD hulls of the OBJ
  EXPECT_DOUBLE_EQ(banana->mass, 0.066);
  EXPECT_OK(GraspSimulator::Create(*banana).status());
}

TEST(BenchObjectTest, YcbScaleFromTheUrdfIsApplied) {
  SKIP_WITHOUT_SHARED_DATA(dir, "meshes/ycb/YcbMasterChefCan");
  auto can = LoadYcbObject(dir, 25);
  ASSERT_OK(can);
  // The URDF scales the collision mesh by 0.7: 14.1 cm of OBJ height
  // becomes 9.9 cm.
  EXPECT_NEAR(PartBounds(*can).sizes().z(), 0.141 * 0.7, 0.002);
}

TEST(BenchObjectTest, MissingYcbDirectoryIsNotFound) {
  EXPECT_THAT(LoadYcbObject("/nonexistent/YcbBanana", 1),
              StatusIs(StatusCode::kNotFound, HasSubstr("collision_vhacd")));
}

TEST(DemonstrationTest, SearchFindsAGraspOfACan) {
  auto sim = CanOnTable();
  Rng rng(1);
  auto view = sim->RenderView(Camera(), HeadCamera(), rng);
  ASSERT_OK(view);
  const auto candidates =
      CandidateGrasps(*view, GripperParams{}, GraspMotion().arm_base_W);
  ASSERT_FALSE(candidates.empty());
  // A can is taller than wide: a teacher tries a side grasp first.
  EXPECT_EQ(candidates.front().kind, "side");
  auto demo = FindDemonstration(*sim, *view);
  ASSERT_OK(demo);
  EXPECT_EQ(demo->execution.outcome, GraspOutcome::kSuccess);
  EXPECT_GE(demo->attempts, 1);
}

TEST(DemonstrationTest, RejectedCandidatesAreNotSimulated) {
  auto sim = CanOnTable();
  Rng rng(1);
  auto view = sim->RenderView(Camera(), HeadCamera(), rng);
  ASSERT_OK(view);
  auto demo =
      FindDemonstration(*sim, *view, {}, [](const Pose&) { return false; });
  EXPECT_THAT(demo, StatusIs(StatusCode::kNotFound, HasSubstr("0 simulated")));
}

TEST(DemonstrationTest, GripperPoseAxes) {
  const Pose X =
      GripperPose({1, 2, 3}, -Vector3d::UnitZ(), Vector3d(1.0, 1.0, 0.3));
  const Eigen::Matrix3d R = X.orientation.toRotationMatrix();
  EXPECT_TRUE(R.col(2).isApprox(-Vector3d::UnitZ()));
  EXPECT_NEAR(R.col(1).dot(R.col(2)), 0.0, 1e-12);
  EXPECT_NEAR(R.col(1).normalized().dot(Vector3d(1, 1, 0).normalized()), 1.0,
              1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(std::atan2(R(1, 1), R(0, 1))), kPi / 4, 1e-12);
}

}  // namespace
}  // namespace engram::grasp_bench
