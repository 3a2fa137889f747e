// The open-set category answer over HTTP, from the real engramd: after a
// teacher has taught a few categories, views of the taught ones are answered
// with their category (known true); views of shapes nobody taught are
// answered "Unknown" (known false, with the nearest category beside it) when
// they are far from every taught view, and otherwise with a confidence below
// that of every taught view. And "Unknown" cannot be taught as a category.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

const std::vector<std::string> kTaught = {"box", "can", "mug"};

// Shapes unlike the taught ones, each seen from a seeded viewpoint.
perception::PointCloud UntaughtView(const std::string& shape, uint64_t seed) {
  Rng rng(seed);
  perception::PointCloud full;
  if (shape == "plate") {
    full = synthetic::SampleCylinder(0.12, 0.015, 2400, rng);
  } else if (shape == "rod") {
    full = synthetic::SampleBox(Eigen::Vector3d(0.32, 0.02, 0.02), 2400, rng);
  } else if (shape == "tray") {
    full = synthetic::SampleBox(Eigen::Vector3d(0.34, 0.24, 0.02), 2400, rng);
  } else if (shape == "pole") {
    full = synthetic::SampleCylinder(0.01, 0.34, 2400, rng);
  } else {
    full = synthetic::SampleCylinder(0.11, 0.09, 2400, rng);  // a drum
  }
  const double azimuth = rng.Uniform(0, 6.283185307179586);
  const Eigen::Vector3d eye(0.6 * std::cos(azimuth), 0.6 * std::sin(azimuth),
                            0.45);
  return synthetic::FacingPoints(full, eye);
}

TEST(OpenSetTest, UntaughtShapesAreUnknownOrLessConfidentThanTaughtOnes) {
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::unique_ptr<EngramdProcess>> server = EngramdProcess::Start(
      dir.File("engram.db"), dir.path(), {"--tokens", tokens});
  ASSERT_OK(server);
  client::Client teacher = ClientOn((*server)->port(), kTeacherToken);
  client::Client robot = ClientOn((*server)->port(), kRobotToken);
  for (const std::string& kind : kTaught) {
    for (uint64_t seed = 1; seed <= 8; ++seed) {
      api::TeachViewRequest teach;
      teach.cloud = ToWire(SyntheticView(kind, seed));
      ASSERT_OK(teacher.TeachView(kind, teach));
    }
  }

  double least_taught_confidence = 1.0;
  for (const std::string& kind : kTaught) {
    for (uint64_t seed = 60; seed < 64; ++seed) {
      api::RecognizeRequest ask;
      ask.cloud = ToWire(SyntheticView(kind, seed));
      StatusOr<api::RecognizeResponse> r = robot.Recognize(ask);
      ASSERT_OK(r);
      SCOPED_TRACE(kind + " seed " + std::to_string(seed));
      EXPECT_TRUE(r->known);
      EXPECT_EQ(r->category, kind);
      EXPECT_EQ(r->nearest, kind);
      ASSERT_TRUE(r->confidence.has_value());
      EXPECT_LE(*r->confidence, 1.0);
      least_taught_confidence =
          std::min(least_taught_confidence, *r->confidence);
    }
  }
  // The rod and the pole are far from every taught view: Unknown. The
  // plate, tray and drum lie within the threshold of a taught category (a
  // flat box, a wide can): they are answered with it, but less confidently
  // than any view of a taught category.
  std::set<std::string> unknown_shapes;
  for (const std::string shape : {"plate", "rod", "tray", "pole", "drum"}) {
    for (uint64_t seed = 1; seed <= 2; ++seed) {
      api::RecognizeRequest ask;
      ask.cloud = ToWire(UntaughtView(shape, seed));
      StatusOr<api::RecognizeResponse> r = robot.Recognize(ask);
      ASSERT_OK(r);
      SCOPED_TRACE(std::string(shape) + " seed " + std::to_string(seed));
      ASSERT_TRUE(r->nearest.has_value());
      EXPECT_THAT(kTaught, ::testing::Contains(*r->nearest));
      ASSERT_TRUE(r->confidence.has_value());
      EXPECT_GE(*r->confidence, 0.0);
      EXPECT_LE(*r->confidence, 1.0);
      // The raw scores are still there, under their own names.
      ASSERT_FALSE(r->scores.empty());
      EXPECT_EQ(r->scores.front().category, *r->nearest);
      if (r->known) {
        EXPECT_EQ(r->category, r->nearest);
        EXPECT_LT(*r->confidence, least_taught_confidence);
      } else {
        EXPECT_EQ(r->category, "Unknown");
        unknown_shapes.insert(shape);
      }
    }
  }
  EXPECT_EQ(unknown_shapes, (std::set<std::string>{"pole", "rod"}));

  api::TeachViewRequest teach;
  teach.cloud = ToWire(SyntheticView("box", 99));
  StatusOr<api::TeachViewResponse> refused =
      teacher.TeachView("Unknown", teach);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(teacher.last_exchange().response.body,
              ::testing::HasSubstr("not a category"));
}

}  // namespace
}  // namespace engram::testing
