// The learners' costs: classify over C categories, recognise over I stored
// instances, plan a grasp on a 5,000-point object.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "common/check.h"
#include "common/random.h"
#include "models/affordance_memory.h"
#include "models/category_model.h"
#include "models/category_recognizer.h"
#include "models/grasp_memory.h"
#include "perception/good.h"
#include "tools/synthetic_shapes.h"

namespace engram::bench {
namespace {

// A GOOD-like histogram (15 x 15 x 3, each projection summing to 1, about
// 40% of bins occupied), so the arithmetic sees realistic values.
std::vector<float> RandomGoodLike(Rng& rng) {
  constexpr size_t kPerProjection = 225;
  std::vector<float> h(3 * kPerProjection, 0.0f);
  for (size_t p = 0; p < 3; ++p) {
    double sum = 0.0;
    for (size_t i = 0; i < kPerProjection; ++i) {
      const double v = rng.Uniform() < 0.4 ? rng.Uniform() : 0.0;
      h[p * kPerProjection + i] = static_cast<float>(v);
      sum += v;
    }
    for (size_t i = 0; i < kPerProjection; ++i) {
      h[p * kPerProjection + i] =
          static_cast<float>(h[p * kPerProjection + i] / sum);
    }
  }
  return h;
}

void BM_CategoryClassify(benchmark::State& state) {
  const int categories = static_cast<int>(state.range(0));
  Rng rng(1);
  models::CategoryModel model;
  for (int k = 0; k < categories; ++k) {
    for (int v = 0; v < 3; ++v) {
      KS_CHECK(
          model.Teach("c" + std::to_string(k), RandomGoodLike(rng), 1500).ok());
    }
  }
  const std::vector<float> query = RandomGoodLike(rng);
  for (auto _ : state) {
    auto result = model.Classify(query, 1500);
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * categories);
}
BENCHMARK(BM_CategoryClassify)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMicrosecond);

// A recognizer taught `categories` categories of `views` random views each,
// its statistics fitted.
models::CategoryRecognizer TaughtRecognizer(int categories, int views,
                                            Rng& rng) {
  models::CategoryRecognizer recognizer;
  for (int k = 0; k < categories; ++k) {
    for (int v = 0; v < views; ++v) {
      KS_CHECK(
          recognizer
              .Teach("c" + std::to_string(k), {RandomGoodLike(rng), 1500, {}})
              .ok());
    }
  }
  recognizer.UpdateCalibration();
  return recognizer;
}

// The open-set answer (models/category_recognizer.h) beside the bare naive
// Bayes above: C categories of `views` views each, calibrated once.
void BM_RecognizerClassify(benchmark::State& state) {
  const int categories = static_cast<int>(state.range(0));
  Rng rng(1);
  const models::CategoryRecognizer recognizer =
      TaughtRecognizer(categories, static_cast<int>(state.range(1)), rng);
  const models::ViewFeatures query{RandomGoodLike(rng), 1500, {}};
  for (auto _ : state) {
    auto result = recognizer.Classify(query);
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * categories);
}
BENCHMARK(BM_RecognizerClassify)
    ->Args({10, 3})
    ->Args({10, 50})
    ->Args({100, 20})
    ->Args({1000, 3})
    ->Unit(benchmark::kMicrosecond);

// Teaching one view and refitting what depends on it (the category's own
// statistics and the confidence curves), as engramd does per teach.
void BM_RecognizerTeach(benchmark::State& state) {
  Rng rng(2);
  models::CategoryRecognizer recognizer = TaughtRecognizer(
      static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), rng);
  const models::ViewFeatures view{RandomGoodLike(rng), 1500, {}};
  for (auto _ : state) {
    KS_CHECK(recognizer.Teach("c0", view).ok());
    recognizer.UpdateCalibration();
  }
}
BENCHMARK(BM_RecognizerTeach)
    ->Args({10, 20})
    ->Args({100, 20})
    ->Iterations(40)
    ->Unit(benchmark::kMillisecond);

// Teaching one view into a model of C categories: O(descriptor length),
// whatever C is.
void BM_CategoryTeach(benchmark::State& state) {
  const int categories = static_cast<int>(state.range(0));
  Rng rng(2);
  models::CategoryModel model;
  for (int k = 0; k < categories; ++k) {
    KS_CHECK(
        model.Teach("c" + std::to_string(k), RandomGoodLike(rng), 1500).ok());
  }
  const std::vector<float> view = RandomGoodLike(rng);
  for (auto _ : state) {
    KS_CHECK(model.Teach("c0", view, 1500).ok());
  }
}
BENCHMARK(BM_CategoryTeach)->Arg(10)->Arg(10000)->Unit(benchmark::kMicrosecond);

// The memory sizes (stored instances) both affordance scans are timed at,
// so that the two stand side by side.
void AffordanceMemorySizes(benchmark::internal::Benchmark* b) {
  for (int instances : {1000, 10000, 100000}) b->Arg(instances);
}

void RunAffordanceRecognize(benchmark::State& state, bool half_precision) {
  const int instances = static_cast<int>(state.range(0));
  Rng rng(3);
  models::AffordanceParams params;
  params.half_precision_scan = half_precision;
  models::AffordanceMemory memory(params);
  for (int i = 0; i < instances; ++i) {
    KS_CHECK(
        memory.Teach(i, "a" + std::to_string(i % 7), RandomGoodLike(rng)).ok());
  }
  const std::vector<float> query = RandomGoodLike(rng);
  size_t checks = 0;
  for (auto _ : state) {
    auto answer = memory.Recognize(query);
    checks = answer->exact_checks;
    benchmark::DoNotOptimize(answer);
  }
  state.SetItemsProcessed(state.iterations() * instances);
  state.counters["exact_checks"] = static_cast<double>(checks);
}

// The default scan (half-precision copy, AVX2/FMA/F16C when present).
void BM_AffordanceRecognize(benchmark::State& state) {
  RunAffordanceRecognize(state, true);
}
BENCHMARK(BM_AffordanceRecognize)
    ->Apply(AffordanceMemorySizes)
    ->Unit(benchmark::kMillisecond);

// The float matrix-vector product (the fallback without AVX2).
void BM_AffordanceRecognizeFloat(benchmark::State& state) {
  RunAffordanceRecognize(state, false);
}
BENCHMARK(BM_AffordanceRecognizeFloat)
    ->Apply(AffordanceMemorySizes)
    ->Unit(benchmark::kMillisecond);

// Planning on a 5,000-point object against the templates of one
// affordance (normals, candidate spin images, matching, transfer).
void BM_GraspPlan(benchmark::State& state) {
  const int templates = static_cast<int>(state.range(0));
  Rng rng(4);
  const perception::PointCloud object = synthetic::SampleAsymmetric(5000, rng);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  models::GraspMemory memory;
  for (int k = 0; k < templates; ++k) {
    // Grasps around the object, approaching horizontally at two heights.
    const double angle = 2.0 * M_PI * k / templates;
    const Eigen::Vector3d approach(-std::cos(angle), -std::sin(angle), 0.0);
    perception::Pose X_WG;
    Eigen::Matrix3d R;
    R.col(2) = approach;
    R.col(0) = up;
    R.col(1) = R.col(2).cross(R.col(0));
    X_WG.orientation = Eigen::Quaterniond(R);
    X_WG.position =
        Eigen::Vector3d(0.0, 0.0, k % 2 ? 0.02 : 0.03) - 0.12 * approach;
    auto t = models::MakeGraspTemplate(object, up, X_WG, "side");
    KS_CHECK(t.ok()) << t.status().ToString();
    KS_CHECK(memory.Add(k, *t).ok());
  }
  Rng move(5);
  const perception::PointCloud target =
      synthetic::Transformed(synthetic::WithNoise(object, 0.001, move),
                             Eigen::AngleAxisd(1.0, up).toRotationMatrix(),
                             Eigen::Vector3d(0.4, 0.1, 0.0));
  size_t scored = 0;
  for (auto _ : state) {
    auto plan = memory.Plan(target, up, "side");
    KS_CHECK(plan.ok() && plan->found);
    scored = plan->candidates_scored;
    benchmark::DoNotOptimize(plan);
  }
  state.counters["candidates"] = static_cast<double>(scored);
}
BENCHMARK(BM_GraspPlan)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond);

// Building one template (normals, key point, spin images for the variance).
void BM_GraspTeach(benchmark::State& state) {
  Rng rng(4);
  const perception::PointCloud object = synthetic::SampleAsymmetric(5000, rng);
  perception::Pose X_WG;
  X_WG.orientation = Eigen::Quaterniond(
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()));
  X_WG.position = Eigen::Vector3d(0.12, -0.01, 0.065);
  for (auto _ : state) {
    auto t = models::MakeGraspTemplate(object, Eigen::Vector3d::UnitZ(), X_WG,
                                       "side");
    KS_CHECK(t.ok()) << t.status().ToString();
    benchmark::DoNotOptimize(t);
  }
}
BENCHMARK(BM_GraspTeach)->Unit(benchmark::kMillisecond);

// Not a speed figure: how often a taught grasp transfers to another noisy
// sample of the same object, moved on the table, within the tolerance of
// the acceptance test (5 mm, 3 degrees), for covariance shrinkage lambda =
// range(0) / 100. 5 object sizes x 6 grasps, each taught on one sample and
// planned on another (1 mm noise) moved by a seeded motion about the table
// normal; counters: success rate and median errors. docs/models.md.
void BM_GraspTransferStudy(benchmark::State& state) {
  models::GraspParams params;
  params.covariance_shrinkage = static_cast<double>(state.range(0)) / 100.0;
  // range(1) == 1: plan on the taught cloud itself (moved), not another
  // sample.
  const bool same_cloud = state.range(1) == 1;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  std::vector<double> position_errors, angle_errors;
  int successes = 0, trials = 0;
  for (auto _ : state) {
    position_errors.clear();
    angle_errors.clear();
    successes = trials = 0;
    Rng rng(77);
    for (double scale : {0.8, 0.9, 1.0, 1.1, 1.2}) {
      const perception::PointCloud taught =
          synthetic::SampleAsymmetric(5000, rng, scale);
      const perception::PointCloud resampled = synthetic::WithNoise(
          synthetic::SampleAsymmetric(5000, rng, scale), 0.001, rng);
      const perception::PointCloud& other = same_cloud ? taught : resampled;
      for (int g = 0; g < 6; ++g) {
        // A grasp at a random surface point, 4 cm out along its outward
        // direction from the object's vertical axis through the centroid.
        // (Not on the bottom face: nothing grasps through the table.)
        Eigen::Vector3d p = taught.points[rng.Below(taught.size())];
        while (p.z() < 0.005) p = taught.points[rng.Below(taught.size())];
        Eigen::Vector3d out(p.x(), p.y(), 0.0);
        if (out.norm() < 1e-6) out = Eigen::Vector3d::UnitX();
        out.normalize();
        Eigen::Matrix3d R;
        R.col(2) = -out;
        R.col(0) = up;
        R.col(1) = R.col(2).cross(R.col(0));
        perception::Pose X_WG;
        X_WG.orientation = Eigen::Quaterniond(R);
        X_WG.position = p + 0.04 * out;
        auto t = models::MakeGraspTemplate(taught, up, X_WG, "g", params);
        if (!t.ok()) continue;
        models::GraspMemory memory;
        KS_CHECK(memory.Add(1, *t).ok());
        Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
        motion.linear() =
            Eigen::AngleAxisd(rng.Uniform(0.0, 6.283), up).toRotationMatrix();
        motion.translation() =
            Eigen::Vector3d(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), 0);
        auto plan = memory.Plan(synthetic::Transformed(other, motion.linear(),
                                                       motion.translation()),
                                up, "g", std::nullopt, params);
        KS_CHECK(plan.ok());
        ++trials;
        if (!plan->found) continue;
        const perception::Pose expected =
            perception::Pose::FromIsometry(motion * X_WG.ToIsometry());
        const double dp = (plan->best.X_WG.position - expected.position).norm();
        const double da = perception::AngleBetween(plan->best.X_WG.orientation,
                                                   expected.orientation) *
                          180.0 / M_PI;
        position_errors.push_back(dp);
        angle_errors.push_back(da);
        if (dp < 0.005 && da < 3.0) ++successes;
      }
    }
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2),
                     v.end());
    return v[v.size() / 2];
  };
  state.counters["trials"] = trials;
  state.counters["success_rate"] =
      trials > 0 ? static_cast<double>(successes) / trials : 0.0;
  state.counters["median_mm"] = 1000.0 * median(position_errors);
  state.counters["median_deg"] = median(angle_errors);
  state.counters["max_mm"] =
      position_errors.empty()
          ? 0.0
          : 1000.0 * *std::max_element(position_errors.begin(),
                                       position_errors.end());
  state.counters["max_deg"] =
      angle_errors.empty()
          ? 0.0
          : *std::max_element(angle_errors.begin(), angle_errors.end());
}
BENCHMARK(BM_GraspTransferStudy)
    ->Args({0, 0})
    ->Args({20, 0})
    ->Args({50, 0})
    ->Args({100, 0})
    ->Args({50, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace engram::bench
