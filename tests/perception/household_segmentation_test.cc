// Detection on generated household scenes (tools/datagen, rendered by the
// simulated Kinect with its noise and disparity steps), the objects that
// refinement used to cut apart: handles, the inside of cups and pots,
// fruit whose noisy normals make many small patches. Needs no shared data.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "perception/detection.h"
#include "perception/segmentation_metrics.h"
#include "tests/testing/scene_sequences.h"
#include "tests/testing/status_matchers.h"

namespace engram::perception {
namespace {

struct Scored {
  SegmentationScore score;
  int frames = 0;
};

// Detects every frame of a generated sequence of `categories` and scores it
// as `engram segment-eval` does (object n of the sequence as mOSD object
// n + 1).
Scored DetectAndScore(const std::vector<std::string>& categories, uint64_t seed,
                      const DetectionParams& params = {}) {
  testing::SceneSequenceParams p =
      testing::StillScene(seed, /*frames=*/6, /*objects=*/4);
  p.categories = categories;
  StatusOr<std::vector<testing::SceneFrame>> frames =
      testing::GenerateSceneSequence(p);
  EXPECT_OK(frames);
  Scored out;
  if (!frames.ok()) return out;
  for (const testing::SceneFrame& frame : *frames) {
    std::vector<uint32_t> labels(frame.cloud.labels.size());
    for (size_t i = 0; i < labels.size(); ++i) {
      const uint32_t name = frame.cloud.labels[i];
      labels[i] = name == 0 ? 0 : 10 * (name + 1);
    }
    StatusOr<SceneDetection> d = DetectObjects(frame.cloud, params);
    EXPECT_OK(d);
    if (!d.ok()) continue;
    std::vector<std::vector<int>> segments;
    for (const DetectedObject& o : d->objects) segments.push_back(o.indices);
    StatusOr<SegmentationScore> s = ScoreSegmentation(labels, segments);
    EXPECT_OK(s);
    if (s.ok()) out.score.Add(*s);
    ++out.frames;
  }
  return out;
}

void Print(const char* what, const Scored& s) {
  std::printf(
      "%s: %d frames, %d objects, %d segments, F1 %.3f, over %d, "
      "under %d\n",
      what, s.frames, s.score.objects, s.score.segments, s.score.f1(),
      s.score.over_segmented, s.score.under_segmented);
}

TEST(HouseholdSegmentationTest, HandledAndHollowObjectsAreFoundWhole) {
  const Scored s =
      DetectAndScore({"mug", "cup", "teapot", "bottle", "cooking_pot"}, 7);
  Print("mugs, cups, teapots, bottles, pots", s);
  ASSERT_EQ(s.frames, 6);
  EXPECT_GE(s.score.recall(), 0.9);
  EXPECT_GE(s.score.f1(), 0.9);
  EXPECT_EQ(s.score.under_segmented, 0);
}

TEST(HouseholdSegmentationTest, FruitIsNotCutIntoPatches) {
  const Scored s = DetectAndScore({"apple", "orange", "pear", "lemon"}, 7);
  Print("fruit", s);
  ASSERT_EQ(s.frames, 6);
  EXPECT_GE(s.score.f1(), 0.9);
  EXPECT_EQ(s.score.under_segmented, 0);
}

TEST(HouseholdSegmentationTest, PartsNarrowerThanMinPartWidthJoinTheirObject) {
  // The rule is what makes the difference: with parts as narrow as objects
  // (min_part_width = min_object_width) the same scenes are cut apart.
  DetectionParams narrow;
  narrow.min_part_width = narrow.min_object_width;
  const std::vector<std::string> categories = {"mug", "cup", "teapot",
                                               "cooking_pot"};
  const Scored with = DetectAndScore(categories, 7);
  const Scored without = DetectAndScore(categories, 7, narrow);
  Print("default", with);
  Print("min_part_width = min_object_width", without);
  EXPECT_LT(with.score.over_segmented, without.score.over_segmented);
  EXPECT_GT(with.score.f1(), without.score.f1());
}

}  // namespace
}  // namespace engram::perception
