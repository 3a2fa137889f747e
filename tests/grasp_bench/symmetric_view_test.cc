// Table-frame GOOD of the upright soda can seen by the benchmark's camera
// at 8 seeded positions (docs/descriptors.md, "Table-frame sign"): with the
// default sign rule the views agree; deciding the flip by X alone splits
// them into two mirrored groups.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "common/random.h"
#include "perception/good.h"
#include "tests/testing/status_matchers.h"
#include "tools/datagen/depth_camera.h"
#include "tools/grasp_bench/protocol.h"

namespace engram::grasp_bench {
namespace {

struct Spread {
  double min = 1e9, max = 0.0;
};

Spread PairwiseL1(const std::vector<std::vector<float>>& d) {
  Spread s;
  for (size_t i = 0; i < d.size(); ++i) {
    for (size_t j = i + 1; j < d.size(); ++j) {
      const double l1 = perception::L1Distance(d[i], d[j]);
      s.min = std::min(s.min, l1);
      s.max = std::max(s.max, l1);
    }
  }
  return s;
}

TEST(SymmetricViewTest, UprightCanViewsAgreeInTheTableFrame) {
  BenchObject can;
  for (const BenchObject& o : GeneratedObjects()) {
    if (o.number == 7) can = o;
  }
  ASSERT_EQ(can.number, 7);
  const BenchmarkParams p;
  auto sim = GraspSimulator::Create(can, p.scene);
  ASSERT_OK(sim);
  auto stable = (*sim)->FindStablePoses();
  ASSERT_OK(stable);
  const StablePose* upright = nullptr;
  for (const StablePose& s : *stable) {
    if (s.name == "upright") upright = &s;
  }
  ASSERT_NE(upright, nullptr);
  const Eigen::Isometry3d X_WC = datagen::LookAt(p.camera_eye, p.camera_target);
  const auto scenes = TrialScenes({*upright}, 8, p.position_jitter, 17);
  std::vector<std::vector<float>> by_default, by_x;
  perception::GoodParams x_only;
  x_only.sign_rule = perception::SignRule::kThirdMomentX;
  for (size_t k = 0; k < scenes.size(); ++k) {
    ASSERT_OK((*sim)->PlaceObject(scenes[k].second).status());
    Rng rng(100 + k);
    auto view = (*sim)->RenderView(p.camera, X_WC, rng);
    ASSERT_OK(view);
    auto a = perception::ComputeTableGood(*view, Eigen::Vector3d::UnitZ());
    auto b =
        perception::ComputeTableGood(*view, Eigen::Vector3d::UnitZ(), x_only);
    ASSERT_OK(a);
    ASSERT_OK(b);
    by_default.push_back(a->histogram);
    by_x.push_back(b->histogram);
  }
  const Spread s = PairwiseL1(by_default), x = PairwiseL1(by_x);
  std::printf(
      "upright can, 8 views, pairwise L1: default %.3f to %.3f, "
      "X only %.3f to %.3f\n",
      s.min, s.max, x.min, x.max);
  RecordProperty("default_max", std::to_string(s.max));
  RecordProperty("x_only_max", std::to_string(x.max));
  EXPECT_LT(s.max, 0.5);  // measured 0.31; a mirrored pair is 2.7 apart
  // The rule this replaced: its worst pair is a mirror image.
  EXPECT_GT(x.max, 1.0);
}

}  // namespace
}  // namespace engram::grasp_bench
