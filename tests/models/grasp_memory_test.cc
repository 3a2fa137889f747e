#include "models/grasp_memory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "common/random.h"
#include "models/affordance_memory.h"
#include "perception/good.h"
#include "tests/testing/grasp_test_names.h"
#include "tools/synthetic_shapes.h"

namespace engram::models {
namespace {

using ::testing::HasSubstr;

// The moved copy of a pose: X_W'G = X_motion * X_WG.
Pose Moved(const Eigen::Isometry3d& motion, const Pose& X_WG) {
  return Pose::FromIsometry(motion * X_WG.ToIsometry());
}

Eigen::Isometry3d TableMotion(double angle, const Eigen::Vector3d& shift) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, kUp).toRotationMatrix();
  X.translation() = shift;
  return X;
}

PointCloud Apply(const Eigen::Isometry3d& X, const PointCloud& cloud) {
  return synthetic::Transformed(cloud, X.linear(), X.translation());
}

double PositionError(const Pose& a, const Pose& b) {
  return (a.position - b.position).norm();
}
double AngleErrorDegrees(const Pose& a, const Pose& b) {
  return perception::AngleBetween(a.orientation, b.orientation) * 180.0 / M_PI;
}

// A bottle: body and neck, base on z = 0.
PointCloud SampleBottle(Rng& rng) {
  PointCloud body = synthetic::SampleCylinder(0.035, 0.16, 4000, rng);
  PointCloud neck = synthetic::SampleCylinder(0.013, 0.06, 800, rng);
  for (auto& p : neck.points) {
    p.z() += 0.16;
    body.points.push_back(p);
  }
  body.width = static_cast<uint32_t>(body.points.size());
  return body;
}

// The bottle lying on its side along x, resting on z = 0.
PointCloud Toppled(const PointCloud& bottle) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0, 0, 0.035);
  return Apply(X, bottle);
}

class GraspMemoryTest : public ::testing::Test {
 protected:
  GraspMemoryTest() : rng_(21) {
    // An object without any symmetry, so that the corresponding grasp is
    // unique (on a mirror-symmetric object the mirrored grasp is as good).
    object_ = synthetic::SampleAsymmetric(5000, rng_);
    // Side grasp on the tower's +x face, approaching along -x.
    grasp_ = Gripper({0.12, -0.01, 0.065}, -Eigen::Vector3d::UnitX(),
                     Eigen::Vector3d::UnitZ());
  }
  Rng rng_;
  PointCloud object_;
  Pose grasp_;
};

TEST_F(GraspMemoryTest, TemplateKeyPointLiesOnTheGraspLineFacingTheArm) {
  auto t = MakeGraspTemplate(object_, kUp, grasp_, "side_grasp");
  ASSERT_OK(t);
  EXPECT_EQ(t->affordance, "side_grasp");
  EXPECT_EQ(t->spin_image.size(), 153u);
  EXPECT_EQ(t->feature_variance.size(), 154u);
  EXPECT_EQ(t->view_descriptor.size(), 675u);
  EXPECT_OK(ValidateTemplate(*t));
  // Back in W, the key point is on the +x face where the line meets it.
  auto good = perception::ComputeTableGood(object_, kUp);
  ASSERT_OK(good);
  Eigen::Isometry3d X_TW;
  X_TW.matrix() = good->transform;
  const Eigen::Vector3d p_WK = X_TW.inverse() * t->key_point_T;
  EXPECT_NEAR(p_WK.x(), 0.08, 0.004);
  EXPECT_NEAR(p_WK.y(), -0.01, 0.004);
  EXPECT_NEAR(p_WK.z(), 0.065, 0.004);
  const Eigen::Vector3d n_WK = X_TW.linear().transpose() * t->key_normal_T;
  EXPECT_GT(n_WK.dot(Eigen::Vector3d::UnitX()), 0.95);
  // The radius is the distance to the box centre.
  EXPECT_NEAR(t->radius, (p_WK - good->box_center).norm(), 1e-9);
  // The request form builds the same template.
  auto same =
      MakeGraspTemplate(GraspTeachRequest{object_, kUp, grasp_, "side_grasp"});
  ASSERT_OK(same);
  EXPECT_EQ(same->spin_image, t->spin_image);
  EXPECT_EQ(same->key_point_T, t->key_point_T);
  // And X_TG maps back to the taught pose.
  const Pose back = Pose::FromIsometry(X_TW.inverse() * t->X_TG.ToIsometry());
  EXPECT_LT(PositionError(back, grasp_), 1e-9);
  EXPECT_LT(AngleErrorDegrees(back, grasp_), 1e-6);
}

TEST_F(GraspMemoryTest, GraspTransfersToTheMovedObject) {
  auto t = MakeGraspTemplate(object_, kUp, grasp_, "side_grasp");
  ASSERT_OK(t);
  GraspMemory memory;
  ASSERT_OK(memory.Add(7, *t));
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::Isometry3d motion =
        TableMotion(0.3 + 1.4 * trial, {0.5 - 0.2 * trial, -0.3, 0.0});
    auto plan = memory.Plan(Apply(motion, object_), kUp, "side_grasp");
    ASSERT_OK(plan);
    ASSERT_TRUE(plan->found) << plan->reason;
    EXPECT_EQ(plan->best.template_id, 7);
    const Pose expected = Moved(motion, grasp_);
    EXPECT_LT(PositionError(plan->best.X_WG, expected), 0.005)
        << "trial " << trial;
    EXPECT_LT(AngleErrorDegrees(plan->best.X_WG, expected), 3.0)
        << "trial " << trial;
  }
}

TEST_F(GraspMemoryTest, GraspTransfersToAnotherSampleOfTheObject) {
  auto t = MakeGraspTemplate(object_, kUp, grasp_, "side_grasp");
  ASSERT_OK(t);
  GraspMemory memory;
  ASSERT_OK(memory.Add(1, *t));
  // Another sampling of the same object with 1 mm sensor noise, moved.
  Rng rng(99);
  const PointCloud other =
      synthetic::WithNoise(synthetic::SampleAsymmetric(5000, rng), 0.001, rng);
  const Eigen::Isometry3d motion = TableMotion(2.0, {-0.2, 0.4, 0.0});
  auto plan = memory.Plan(Apply(motion, other), kUp, "side_grasp");
  ASSERT_OK(plan);
  ASSERT_TRUE(plan->found) << plan->reason;
  const Pose expected = Moved(motion, grasp_);
  EXPECT_LT(PositionError(plan->best.X_WG, expected), 0.005);
  EXPECT_LT(AngleErrorDegrees(plan->best.X_WG, expected), 3.0);
}

TEST_F(GraspMemoryTest,
       UnknownAffordanceAndMissingTemplatesAreAnswersNotErrors) {
  GraspMemory memory;
  auto empty = memory.Plan(object_, kUp, "side_grasp");
  ASSERT_OK(empty);
  EXPECT_FALSE(empty->found);
  EXPECT_THAT(empty->reason, HasSubstr("no grasp template for affordance "
                                       "'side_grasp'"));
  auto t = MakeGraspTemplate(object_, kUp, grasp_, "side_grasp");
  ASSERT_OK(t);
  ASSERT_OK(memory.Add(1, *t));
  auto unknown = memory.Plan(object_, kUp, kUnknownAffordance);
  ASSERT_OK(unknown);
  EXPECT_FALSE(unknown->found);
  EXPECT_THAT(unknown->reason, HasSubstr("Unknown"));
  auto other = memory.Plan(object_, kUp, "top_grasp");
  ASSERT_OK(other);
  EXPECT_FALSE(other->found);
  EXPECT_THAT(other->reason, HasSubstr("'top_grasp'"));
  GraspParams all;
  all.selection = GraspSelection::kAllTemplates;
  auto any = GraspMemory().Plan(object_, kUp, "x", std::nullopt, all);
  ASSERT_OK(any);
  EXPECT_FALSE(any->found);
  EXPECT_THAT(any->reason, HasSubstr("no grasp template has been taught"));
}

TEST_F(GraspMemoryTest,
       WorkspaceFiltersUnreachablePosesAndAlternativesAreRanked) {
  GraspMemory memory;
  // Grasps from four sides: +x face of the tower, -x end of the base, the
  // tower's -y face and the -y side of the base. (Not on the 1.5 cm fin:
  // features thinner than the 3 cm normal radius get unstable normals.)
  const std::vector<Pose> grasps = {
      grasp_, Gripper({-0.12, 0.0, 0.02}, Eigen::Vector3d::UnitX(), kUp),
      Gripper({0.05, -0.07, 0.065}, Eigen::Vector3d::UnitY(), kUp),
      Gripper({-0.02, -0.07, 0.02}, Eigen::Vector3d::UnitY(), kUp)};
  for (size_t k = 0; k < grasps.size(); ++k) {
    auto t = MakeGraspTemplate(object_, kUp, grasps[k], "side");
    ASSERT_OK(t) << "grasp " << k;
    ASSERT_OK(memory.Add(static_cast<int64_t>(100 + k), *t));
  }
  GraspParams many;
  many.max_alternatives = 12;
  auto free_plan = memory.Plan(object_, kUp, "side", std::nullopt, many);
  ASSERT_OK(free_plan);
  ASSERT_TRUE(free_plan->found) << free_plan->reason;
  EXPECT_EQ(free_plan->templates_used, 4u);
  ASSERT_GE(free_plan->alternatives.size(), 3u);
  double previous = free_plan->best.score;
  std::vector<Eigen::Vector3d> keys{free_plan->best.key_point_W};
  for (const GraspCandidate& c : free_plan->alternatives) {
    EXPECT_GE(c.score, previous);
    previous = c.score;
    for (const Eigen::Vector3d& k : keys) {
      EXPECT_GE((c.key_point_W - k).norm(),
                GraspParams().alternative_separation);
    }
    keys.push_back(c.key_point_W);
  }
  // On the taught object itself every template finds its own grasp.
  for (size_t k = 0; k < grasps.size(); ++k) {
    bool seen = false;
    for (const GraspCandidate& c : free_plan->alternatives) {
      seen = seen || (c.template_id == static_cast<int64_t>(100 + k) &&
                      PositionError(c.X_WG, grasps[k]) < 0.005);
    }
    seen =
        seen || (free_plan->best.template_id == static_cast<int64_t>(100 + k) &&
                 PositionError(free_plan->best.X_WG, grasps[k]) < 0.005);
    EXPECT_TRUE(seen) << "grasp " << k;
  }

  // An arm standing at -x that reaches 0.2 m: only the -x grasp is in reach.
  Workspace reach;
  reach.base_position = Eigen::Vector3d(-0.3, 0.0, 0.02);
  reach.max_reach = 0.2;
  auto reachable = memory.Plan(object_, kUp, "side", reach);
  ASSERT_OK(reachable);
  ASSERT_TRUE(reachable->found) << reachable->reason;
  EXPECT_EQ(reachable->best.template_id, 101);
  EXPECT_LT(PositionError(reachable->best.X_WG, grasps[1]), 0.005);
  EXPECT_GT(reachable->unreachable, 0u);
  for (const GraspCandidate& c : reachable->alternatives) {
    EXPECT_TRUE(reach.Contains(c.X_WG.position));
  }
  // A box far from the object: nothing reachable, a plain answer.
  Workspace box;
  box.box_min = Eigen::Vector3d(1.0, 1.0, 1.0);
  box.box_max = Eigen::Vector3d(2.0, 2.0, 2.0);
  auto none = memory.Plan(object_, kUp, "side", box);
  ASSERT_OK(none);
  EXPECT_FALSE(none->found);
  EXPECT_THAT(none->reason, HasSubstr("reachable"));
}

TEST_F(GraspMemoryTest, SelectionModesChooseTheirTemplates) {
  GraspMemory memory;
  auto side = MakeGraspTemplate(object_, kUp, grasp_, "side_grasp");
  ASSERT_OK(side);
  ASSERT_OK(memory.Add(1, *side));
  // A second object (a box) with a top grasp.
  Rng rng(8);
  const PointCloud box = synthetic::SampleBox({0.06, 0.06, 0.12}, 4000, rng);
  auto top = MakeGraspTemplate(
      box, kUp, Gripper({0, 0, 0.16}, -kUp, Eigen::Vector3d::UnitX()),
      "top_grasp");
  ASSERT_OK(top);
  ASSERT_OK(memory.Add(2, *top));

  GraspParams similar;
  similar.selection = GraspSelection::kMostSimilarView;
  const Eigen::Isometry3d motion = TableMotion(0.7, {0.2, 0.2, 0.0});
  auto plan =
      memory.Plan(Apply(motion, box), kUp, "ignored", std::nullopt, similar);
  ASSERT_OK(plan);
  ASSERT_TRUE(plan->found) << plan->reason;
  EXPECT_EQ(plan->affordance, "top_grasp");
  EXPECT_EQ(plan->best.template_id, 2);
  EXPECT_EQ(plan->templates_used, 1u);

  GraspParams all;
  all.selection = GraspSelection::kAllTemplates;
  auto both =
      memory.Plan(Apply(motion, object_), kUp, "ignored", std::nullopt, all);
  ASSERT_OK(both);
  ASSERT_TRUE(both->found) << both->reason;
  EXPECT_EQ(both->affordance, "*");
  EXPECT_EQ(both->templates_used, 2u);
  for (GraspSelection s :
       {GraspSelection::kByAffordance, GraspSelection::kAllTemplates,
        GraspSelection::kMostSimilarView}) {
    auto parsed = ParseGraspSelection(GraspSelectionName(s));
    ASSERT_OK(parsed);
    EXPECT_EQ(*parsed, s);
  }
  EXPECT_THAT(ParseGraspSelection("best"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("best")));
}

TEST_F(GraspMemoryTest, BadTeachingIsAnErrorWithAClearMessage) {
  // Pointing away from the object.
  const Pose away = Gripper({0.3, 0.3, 0.05}, Eigen::Vector3d::UnitX(), kUp);
  EXPECT_THAT(MakeGraspTemplate(object_, kUp, away, "side"),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("grasp line misses the object")));
  // Behind a partial view (half a cylinder's side, seen from +x),
  // approaching along +x: every surface near the line faces away.
  PointCloud half;
  Rng rng(3);
  for (int i = 0; i < 2000; ++i) {
    const double azimuth = rng.Uniform(-1.0, 1.0);
    half.points.emplace_back(0.04 * std::cos(azimuth), 0.04 * std::sin(azimuth),
                             rng.Uniform(0.0, 0.1));
  }
  const Pose behind = Gripper({-0.1, 0.0, 0.05}, Eigen::Vector3d::UnitX(), kUp);
  EXPECT_THAT(MakeGraspTemplate(half, kUp, behind, "side"),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("faces the end effector")));
  Pose bad = grasp_;
  bad.orientation.coeffs() << 0, 0, 0, 2;
  EXPECT_THAT(MakeGraspTemplate(object_, kUp, bad, "side"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("X_WG")));
  EXPECT_THAT(MakeGraspTemplate(object_, kUp, grasp_, ""),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("affordance")));
  EXPECT_THAT(MakeGraspTemplate(object_, kUp, grasp_, kUnknownAffordance),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("reserved")));
  EXPECT_THAT(
      MakeGraspTemplate(object_, Eigen::Vector3d::Zero(), grasp_, "s"),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("table_normal")));
  EXPECT_THAT(MakeGraspTemplate(PointCloud{}, kUp, grasp_, "s"),
              StatusIs(StatusCode::kInvalidArgument));
  GraspParams params;
  params.covariance_shrinkage = 2.0;
  EXPECT_THAT(MakeGraspTemplate(object_, kUp, grasp_, "s", params),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("covariance_shrinkage")));
  Workspace half_box;
  half_box.box_min = Eigen::Vector3d::Zero();
  EXPECT_THAT(GraspMemory().Plan(object_, kUp, "s", half_box),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("box_max")));
}

TEST_F(GraspMemoryTest, AddRemoveAndValidateTemplates) {
  auto t = MakeGraspTemplate(object_, kUp, grasp_, "side");
  ASSERT_OK(t);
  GraspMemory memory;
  ASSERT_OK(memory.Add(3, *t));
  EXPECT_THAT(memory.Add(3, *t), StatusIs(StatusCode::kAlreadyExists));
  ASSERT_EQ(memory.List().size(), 1u);
  EXPECT_EQ(memory.List()[0].first, 3);
  GraspTemplate broken = *t;
  broken.spin_image.pop_back();
  EXPECT_THAT(memory.Add(4, broken),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("spin_image")));
  broken = *t;
  broken.X_TG.orientation.coeffs() << 0, 0, 0, 0;
  EXPECT_THAT(memory.Add(4, broken),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("X_TG")));
  broken = *t;
  broken.feature_variance[5] = -1.0;
  EXPECT_THAT(memory.Add(4, broken), StatusIs(StatusCode::kInvalidArgument,
                                              HasSubstr("feature_variance")));
  ASSERT_OK(memory.Remove(3));
  EXPECT_THAT(memory.Remove(3), StatusIs(StatusCode::kNotFound));
  EXPECT_EQ(memory.size(), 0u);
}

// The example of docs/design.md section 3: an upright bottle is grasped from
// the side, a toppled one from the top; each pose gets its own affordance and
// template.
TEST(GraspTwoAffordancesTest, EachPoseGetsItsOwnTemplate) {
  Rng rng(5);
  const PointCloud upright = SampleBottle(rng);
  const PointCloud toppled = Toppled(upright);
  // Side: approach along -x at 8 cm height, fingers closing horizontally.
  const Pose side = Gripper({0.075, 0.0, 0.08}, -Eigen::Vector3d::UnitX(),
                            Eigen::Vector3d::UnitZ());
  // Top: straight down onto the lying body, 8 cm from its base.
  const Pose top = Gripper({0.08, 0.0, 0.11}, -kUp, Eigen::Vector3d::UnitY());

  AffordanceMemory affordances;
  auto upright_good = perception::ComputeTableGood(upright, kUp);
  auto toppled_good = perception::ComputeTableGood(toppled, kUp);
  ASSERT_OK(upright_good);
  ASSERT_OK(toppled_good);
  ASSERT_OK(affordances.Teach(1, "side_grasp", upright_good->histogram));
  ASSERT_OK(affordances.Teach(2, "top_grasp", toppled_good->histogram));
  GraspMemory grasps;
  auto side_template = MakeGraspTemplate(upright, kUp, side, "side_grasp");
  auto top_template = MakeGraspTemplate(toppled, kUp, top, "top_grasp");
  ASSERT_OK(side_template);
  ASSERT_OK(top_template);
  ASSERT_OK(grasps.Add(10, *side_template));
  ASSERT_OK(grasps.Add(20, *top_template));

  const Eigen::Isometry3d motion = TableMotion(2.4, {0.3, -0.4, 0.0});
  {
    // The toppled bottle, moved: its table frame is well defined (the axis
    // and the neck), so the plan must be the moved taught pose.
    const PointCloud target = Apply(motion, toppled);
    auto good = perception::ComputeTableGood(target, kUp);
    ASSERT_OK(good);
    auto affordance = affordances.Recognize(good->histogram);
    ASSERT_OK(affordance);
    EXPECT_EQ(affordance->affordance, "top_grasp");
    auto plan = grasps.Plan(target, kUp, affordance->affordance);
    ASSERT_OK(plan);
    ASSERT_TRUE(plan->found) << plan->reason;
    EXPECT_EQ(plan->best.template_id, 20);
    const Pose expected = Moved(motion, top);
    EXPECT_LT(PositionError(plan->best.X_WG, expected), 0.005);
    EXPECT_LT(AngleErrorDegrees(plan->best.X_WG, expected), 3.0);
  }
  {
    // The upright bottle, moved: it is symmetric about its axis, so any
    // azimuth is as good; the plan must keep the taught height, stand-off
    // and tilt of every gripper axis, and approach the axis head on.
    const PointCloud target = Apply(motion, upright);
    auto good = perception::ComputeTableGood(target, kUp);
    ASSERT_OK(good);
    auto affordance = affordances.Recognize(good->histogram);
    ASSERT_OK(affordance);
    EXPECT_EQ(affordance->affordance, "side_grasp");
    auto plan = grasps.Plan(target, kUp, affordance->affordance);
    ASSERT_OK(plan);
    ASSERT_TRUE(plan->found) << plan->reason;
    EXPECT_EQ(plan->best.template_id, 10);
    const Eigen::Vector3d axis_point = motion.translation();
    const Eigen::Vector3d p = plan->best.X_WG.position;
    EXPECT_NEAR(p.z(), 0.08, 0.005);
    const Eigen::Vector2d radial = (p - axis_point).head<2>();
    EXPECT_NEAR(radial.norm(), 0.075, 0.005);
    const Eigen::Matrix3d R = plan->best.X_WG.orientation.toRotationMatrix();
    const Eigen::Matrix3d R_taught = side.orientation.toRotationMatrix();
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(std::asin(std::clamp(R(2, axis), -1.0, 1.0)),
                  std::asin(std::clamp(R_taught(2, axis), -1.0, 1.0)),
                  3.0 * M_PI / 180.0);
    }
    const Eigen::Vector2d approach = R.col(2).head<2>().normalized();
    EXPECT_GT(approach.dot(-radial.normalized()), std::cos(3.0 * M_PI / 180.0));
  }
}

}  // namespace
}  // namespace engram::models
