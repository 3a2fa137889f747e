// Scenes: one organized 640x480 scene with 5 objects, from the
// request body to the answered objects with categories and affordances,
// server-side on one thread, with the per-stage breakdown the answer's
// timing_ms reports (decode, filter, plane, clusters, descriptors,
// recognition; milliseconds of thread CPU time, averaged per iteration).
//   FirstSight: every frame recognises every object (refresh forced): the
//     worst case, as when five new objects appear at once.
//   Tracking: the same scene again and again, as a still table at 30 Hz:
//     tracks are matched and their cached recognition is kept.
//   TrackingPcdBinary / TrackingPcdCompressed: the same, the cloud sent as
//     a PCD file (with colours, as a Kinect's XYZRGB) in the two binary
//     encodings.
//   PcdDecode/{engram,pcl}: ParsePcd of that file alone, engram's reader of
//     the common layouts against PCL's (CloudReadOptions::use_pcl_reader).
//   Segment/{engram,euclidean,lccp}: detection alone on the decoded cloud,
//     against the stock PCL pipelines of perception/scene_baselines.h (the
//     alternative a user would pick), on the same table.
// The knowledge holds 25 categories (the scene's 5 objects, one view each,
// and 20 synthetic ones) and 5 affordance instances.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "bench/bench_util.h"
#include "common/check.h"
#include "perception/cloud_io.h"
#include "perception/detection.h"
#include "perception/scene_baselines.h"
#include "server/knowledge_service.h"
#include "server/scene_service.h"
#include "server/wire_scene.h"
#include "storage/sqlite_store.h"
#include "tests/testing/scene_sequences.h"

namespace engram {
namespace {

struct SceneFixture {
  std::unique_ptr<storage::KnowledgeStore> store;
  std::unique_ptr<server::KnowledgeService> knowledge;
  std::string body;              // xyz32
  std::string body_pcd;          // binary PCD with rgb
  std::string body_pcd_z;        // binary_compressed PCD with rgb
  std::string pcd, pcd_z;        // the two files themselves
  perception::PointCloud cloud;  // the organized scene, as decoded
  size_t objects = 0;
};

// One generated 640x480 scene of `objects` objects (5, or as many of 20
// as fit), its
// encodings, and a knowledge base taught its objects and 20 more
// categories; made once per object count.
SceneFixture& Fixture(int objects = 5) {
  static std::map<int, SceneFixture*>* made = new std::map<int, SceneFixture*>;
  SceneFixture*& f = (*made)[objects];
  if (f == nullptr)
    f = [objects] {
      auto* fx = new SceneFixture;
      testing::SceneSequenceParams params;
      params.seed = 3;
      params.frames = 1;
      params.initial_objects = objects;
      auto frames = testing::GenerateSceneSequence(params);
      KS_CHECK(frames.ok());
      const testing::SceneFrame& frame = frames->front();
      // The generator keeps objects apart on a 1 x 0.7 m table: asked for
      // 20, it places as many as fit (the "objects" counter says how many).
      KS_CHECK(frame.objects.size() >= 5);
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
      perception::PointCloud rgb = frame.cloud;
      rgb.labels.clear();
      if (!rgb.has_colors()) {
        rgb.colors.assign(rgb.size(), perception::Rgb{200, 180, 160});
      }
      fx->cloud = rgb;
      fx->cloud.colors.clear();
      for (auto [encoding, file, body] :
           {std::tuple{perception::PcdEncoding::kBinary, &fx->pcd,
                       &fx->body_pcd},
            std::tuple{perception::PcdEncoding::kBinaryCompressed, &fx->pcd_z,
                       &fx->body_pcd_z}}) {
        StatusOr<std::string> bytes = perception::EncodePcd(rgb, encoding);
        KS_CHECK(bytes.ok());
        *file = *bytes;
        api::SceneRequest p;
        p.cloud.cloud.frame = "camera";
        p.cloud.cloud.encoding = api::CloudEncoding::kPcd;
        p.cloud.cloud.pcd = *bytes;
        *body = api::ToJson(p, api::CloudEncoding::kPcd).dump();
      }
      // Teach the scene's objects through a scratch robot, then 20 more
      // categories.
      server::SceneService teach(fx->knowledge.get());
      auto in = server::wire::DecodeSceneBody(fx->body, {});
      KS_CHECK(in.ok());
      auto out = teach.PostScene("teacher", std::move(in->input));
      KS_CHECK(out.ok());
      fx->objects = out->objects.size();
      for (const server::ObjectSnapshot& o : out->objects) {
        KS_CHECK(teach
                     .TeachCategory("teacher", o.track_id,
                                    "object" + std::to_string(o.track_id),
                                    false, "bench")
                     .ok());
        KS_CHECK(teach
                     .TeachAffordance(
                         "teacher", o.track_id,
                         o.track_id % 2 ? "side_grasp" : "top_grasp", "bench")
                     .ok());
      }
      for (int c = 0; c < 20; ++c) {
        KS_CHECK(fx->knowledge
                     ->TeachView("synthetic" + std::to_string(c),
                                 bench::SyntheticView(
                                     1500, static_cast<uint64_t>(c + 1)),
                                 "world", false, "bench")
                     .ok());
      }
      return fx;
    }();
  return *f;
}

void RunScene(benchmark::State& state, bool force_refresh,
              const std::string SceneFixture::*body = &SceneFixture::body,
              int objects = 5) {
  SceneFixture& fx = Fixture(objects);
  server::SceneOptions options;
  if (force_refresh) options.refresh.min_move = -1.0;
  server::SceneService scenes(fx.knowledge.get(), options);
  api::SceneTimingWire sum;
  size_t categorised = 0;
  for (auto _ : state) {
    // What the handler does: decode, detect-track-recognise, encode.
    StatusOr<server::wire::DecodedScene> in =
        server::wire::DecodeSceneBody(fx.*body, fx.knowledge->limits());
    KS_CHECK(in.ok());
    StatusOr<server::SceneResult> result =
        scenes.PostScene("r1", std::move(in->input));
    KS_CHECK(result.ok());
    const api::SceneResponse out = server::wire::ToWire(*result, *in);
    const api::SceneTimingWire& t = out.timing_ms;
    sum.decode += t.decode;
    sum.filter += t.filter;
    sum.plane += t.plane;
    sum.clusters += t.clusters;
    sum.descriptors += t.descriptors;
    sum.recognition += t.recognition;
    for (const api::SceneObjectWire& o : out.objects) {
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

// As many of twenty objects as fit on the table, every one recognised in
// every frame: the recognition stage of a crowded table.
void BM_SceneFirstSight640x480x20(benchmark::State& state) {
  RunScene(state, true, &SceneFixture::body, 20);
}
BENCHMARK(BM_SceneFirstSight640x480x20)->Unit(benchmark::kMillisecond);

void BM_SceneTracking640x480x5(benchmark::State& state) {
  RunScene(state, false);
}
BENCHMARK(BM_SceneTracking640x480x5)->Unit(benchmark::kMillisecond);

void BM_SceneTrackingPcdBinary640x480x5(benchmark::State& state) {
  RunScene(state, false, &SceneFixture::body_pcd);
}
BENCHMARK(BM_SceneTrackingPcdBinary640x480x5)->Unit(benchmark::kMillisecond);

void BM_SceneTrackingPcdCompressed640x480x5(benchmark::State& state) {
  RunScene(state, false, &SceneFixture::body_pcd_z);
}
BENCHMARK(BM_SceneTrackingPcdCompressed640x480x5)
    ->Unit(benchmark::kMillisecond);

// Arg 0: binary, 1: binary_compressed.
void PcdDecode(benchmark::State& state, bool pcl_reader) {
  SceneFixture& fx = Fixture();
  const std::string& file = state.range(0) == 0 ? fx.pcd : fx.pcd_z;
  perception::CloudReadOptions options;
  options.keep_non_finite = true;
  options.use_pcl_reader = pcl_reader;
  for (auto _ : state) {
    StatusOr<perception::CloudReadResult> r =
        perception::ParsePcd(file, options);
    KS_CHECK(r.ok());
    benchmark::DoNotOptimize(r->cloud.points.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(file.size()));
}
void BM_ScenePcdDecode_engram(benchmark::State& state) {
  PcdDecode(state, false);
}
void BM_ScenePcdDecode_pcl(benchmark::State& state) { PcdDecode(state, true); }
BENCHMARK(BM_ScenePcdDecode_engram)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScenePcdDecode_pcl)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Times segment(cloud) on the fixture's scene, which returns how many
// segments it found; reports their mean count.
template <typename Segment>
void RunSegmentation(benchmark::State& state, const Segment& segment) {
  SceneFixture& fx = Fixture();
  size_t segments = 0;
  for (auto _ : state) segments += segment(fx.cloud);
  state.counters["segments"] =
      static_cast<double>(segments) / static_cast<double>(state.iterations());
}

// How many segments a baseline segmenter found; it must not fail.
template <typename Segments>
size_t CountOf(const StatusOr<Segments>& segments) {
  KS_CHECK(segments.ok());
  return segments->size();
}

void BM_SceneSegment_engram(benchmark::State& state) {
  RunSegmentation(state, [](const auto& cloud) {
    auto d = perception::DetectObjects(cloud);
    KS_CHECK(d.ok());
    return d->objects.size();
  });
}
BENCHMARK(BM_SceneSegment_engram)->Unit(benchmark::kMillisecond);

void BM_SceneSegment_euclidean(benchmark::State& state) {
  RunSegmentation(state, [](const auto& cloud) {
    return CountOf(perception::EuclideanClusterSegments(cloud));
  });
}
BENCHMARK(BM_SceneSegment_euclidean)->Unit(benchmark::kMillisecond);

void BM_SceneSegment_lccp(benchmark::State& state) {
  RunSegmentation(state, [](const auto& cloud) {
    return CountOf(perception::LccpSegments(cloud));
  });
}
BENCHMARK(BM_SceneSegment_lccp)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace engram
