// Scenes (issue 6): one organized 640x480 scene with 5 objects, from the
// request body to the answered objects with categories and affordances,
// server-side on one thread, with the per-stage breakdown the answer's
// timing_ms reports (decode, filter, plane, clusters, descriptors,
// recognition; milliseconds of thread CPU time, averaged per iteration).
//   FirstSight: every frame recognises every object (refresh forced): the
//     worst case, as when five new objects appear at once.
//   Tracking: the same scene again and again, as a still table at 30 Hz:
//     tracks are matched and their cached recognition is kept.
// The knowledge holds 25 categories (the scene's 5 objects, one view each,
// and 20 synthetic ones) and 5 affordance instances.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "bench/bench_util.h"
#include "common/check.h"
#include "server/knowledge_service.h"
#include "server/scene_service.h"
#include "storage/sqlite_store.h"
#include "tests/testing/scene_sequences.h"

namespace engram {
namespace {

struct SceneFixture {
  std::unique_ptr<storage::KnowledgeStore> store;
  std::unique_ptr<server::KnowledgeService> knowledge;
  std::string body;
  size_t objects = 0;
};

SceneFixture& Fixture() {
  static SceneFixture* f = [] {
    auto* fx = new SceneFixture;
    testing::SceneSequenceParams params;
    params.seed = 3;
    params.frames = 1;
    params.initial_objects = 5;
    auto frames = testing::GenerateSceneSequence(params);
    KS_CHECK(frames.ok());
    const testing::SceneFrame& frame = frames->front();
    KS_CHECK(frame.objects.size() == 5);
    auto store = storage::OpenSqliteStore(":memory:");
    KS_CHECK(store.ok());
    fx->store = *std::move(store);
    auto k = server::KnowledgeService::Open(fx->store.get(), {});
    KS_CHECK(k.ok());
    fx->knowledge = *std::move(k);
    api::SceneRequest r;
    r.cloud.cloud.frame = "camera";
    for (const perception::Point& p : frame.cloud.points) {
      r.cloud.cloud.points.push_back({p.x(), p.y(), p.z()});
    }
    r.cloud.width = frame.cloud.width;
    r.cloud.height = frame.cloud.height;
    fx->body = api::ToJson(r, api::CloudEncoding::kXyz32).dump();
    // Teach the scene's objects through a scratch robot, then 20 more
    // categories.
    server::SceneService teach(fx->knowledge.get());
    auto out = teach.PostScene("teacher", fx->body);
    KS_CHECK(out.ok());
    fx->objects = out->objects.size();
    for (const api::SceneObjectWire& o : out->objects) {
      KS_CHECK(teach
                   .TeachCategory("teacher", o.track_id,
                                  "object" + std::to_string(o.track_id), false,
                                  "bench")
                   .ok());
      KS_CHECK(teach
                   .TeachAffordance("teacher", o.track_id,
                                    o.track_id % 2 ? "side_grasp" : "top_grasp",
                                    "bench")
                   .ok());
    }
    for (int c = 0; c < 20; ++c) {
      KS_CHECK(fx->knowledge
                   ->TeachView(
                       "synthetic" + std::to_string(c),
                       bench::SyntheticView(1500, static_cast<uint64_t>(c + 1)),
                       "world", false, "bench")
                   .ok());
    }
    return fx;
  }();
  return *f;
}

void RunScene(benchmark::State& state, bool force_refresh) {
  SceneFixture& fx = Fixture();
  server::SceneOptions options;
  if (force_refresh) options.refresh.min_move = -1.0;
  server::SceneService scenes(fx.knowledge.get(), options);
  api::SceneTimingWire sum;
  size_t categorised = 0;
  for (auto _ : state) {
    StatusOr<api::SceneResponse> out = scenes.PostScene("r1", fx.body);
    KS_CHECK(out.ok());
    const api::SceneTimingWire& t = out->timing_ms;
    sum.decode += t.decode;
    sum.filter += t.filter;
    sum.plane += t.plane;
    sum.clusters += t.clusters;
    sum.descriptors += t.descriptors;
    sum.recognition += t.recognition;
    for (const api::SceneObjectWire& o : out->objects) {
      categorised += o.category.has_value() && o.affordance.has_value();
    }
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["decode_ms"] = sum.decode / n;
  state.counters["filter_ms"] = sum.filter / n;
  state.counters["plane_ms"] = sum.plane / n;
  state.counters["clusters_ms"] = sum.clusters / n;
  state.counters["descriptors_ms"] = sum.descriptors / n;
  state.counters["recognition_ms"] = sum.recognition / n;
  state.counters["objects"] = static_cast<double>(categorised) / n;
}

void BM_SceneFirstSight640x480x5(benchmark::State& state) {
  RunScene(state, true);
}
BENCHMARK(BM_SceneFirstSight640x480x5)->Unit(benchmark::kMillisecond);

void BM_SceneTracking640x480x5(benchmark::State& state) {
  RunScene(state, false);
}
BENCHMARK(BM_SceneTracking640x480x5)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace engram
