// The knowledge server without HTTP: what one recognize or teach costs in
// the service (GOOD, table GOOD, naive Bayes over 100 categories), what
// decoding a request body costs per encoding, and a durable teach's commit.
// bench/server_load.sh measures the same over HTTP with wrk.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "api/cloud.h"
#include "api/messages.h"
#include "bench/bench_util.h"
#include "server/cloud_decode.h"
#include "server/knowledge_service.h"
#include "storage/sqlite_store.h"

namespace engram::bench {
namespace {

// 100 categories of boxes and cylinders of seeded sizes, 3 views each.
perception::PointCloud CategoryView(int k, uint64_t seed, int points) {
  Rng shape(static_cast<uint64_t>(1000 + k));
  Rng rng(seed);
  perception::PointCloud full =
      k % 2 == 0
          ? synthetic::SampleBox(Eigen::Vector3d(shape.Uniform(0.03, 0.25),
                                                 shape.Uniform(0.03, 0.25),
                                                 shape.Uniform(0.03, 0.3)),
                                 2 * points, rng)
          : synthetic::SampleCylinder(shape.Uniform(0.015, 0.1),
                                      shape.Uniform(0.03, 0.3), 2 * points,
                                      rng);
  const double a = rng.Uniform(0, 6.283185307179586);
  perception::PointCloud view = synthetic::FacingPoints(
      full, Eigen::Vector3d(std::cos(a), std::sin(a), 0.5));
  while (static_cast<int>(view.size()) < points) {
    view.points.push_back(view.points[view.size() % 7]);
  }
  view.points.resize(static_cast<size_t>(points));
  return view;
}

struct Loaded {
  std::unique_ptr<storage::KnowledgeStore> store;
  std::unique_ptr<server::KnowledgeService> service;
};

Loaded HundredCategories(const std::string& path, storage::Synchronous sync) {
  storage::SqliteStoreOptions o;
  o.synchronous = sync;
  Loaded l;
  l.store = *storage::OpenSqliteStore(path, o);
  l.service = *server::KnowledgeService::Open(l.store.get(), {});
  for (int k = 0; k < 100; ++k) {
    for (uint64_t s = 0; s < 3; ++s) {
      KS_CHECK(l.service
                   ->TeachView("cat" + std::to_string(k),
                               CategoryView(
                                   k, 1000 * static_cast<uint64_t>(k) + s, 500),
                               "camera", false, "bench")
                   .ok());
    }
  }
  return l;
}

void BM_ServiceRecognize100Categories(benchmark::State& state) {
  static Loaded l = HundredCategories(":memory:", storage::Synchronous::kOff);
  const perception::PointCloud object = CategoryView(17, 99, 2000);
  for (auto _ : state) {
    auto r =
        l.service->Recognize(object, "camera", Eigen::Vector3d::UnitZ(), 5);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ServiceRecognize100Categories)->Unit(benchmark::kMicrosecond);

void BM_GoodOnly2000(benchmark::State& state) {
  const perception::PointCloud object = CategoryView(17, 99, 2000);
  for (auto _ : state) {
    auto d = perception::ComputeGood(object);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_GoodOnly2000)->Unit(benchmark::kMicrosecond);

// Body decoding, from the bytes on the wire to a PointCloud.
void BM_DecodeRecognizeBody(benchmark::State& state) {
  const auto encoding = static_cast<api::CloudEncoding>(state.range(0));
  const perception::PointCloud object = CategoryView(17, 99, 2000);
  api::RecognizeRequest req;
  req.cloud = server::ToWireCloud(object, "camera");
  const std::string body = api::ToJson(req, encoding).dump();
  for (auto _ : state) {
    auto json = api::ParseJson(body);
    auto r = api::ParseRecognizeRequest(*json, {});
    auto cloud = server::ToPointCloud(r->cloud, "/cloud", {});
    benchmark::DoNotOptimize(cloud);
  }
  state.SetLabel(std::string(api::CloudEncodingName(encoding)) + ", " +
                 std::to_string(body.size()) + " bytes");
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(body.size()));
}
BENCHMARK(BM_DecodeRecognizeBody)
    ->Arg(static_cast<int>(api::CloudEncoding::kPoints))
    ->Arg(static_cast<int>(api::CloudEncoding::kXyz32))
    ->Unit(benchmark::kMicrosecond);

// A teach into a file database: GOOD, the compressed raw view, the commit.
void BM_ServiceTeach(benchmark::State& state) {
  const auto sync = static_cast<storage::Synchronous>(state.range(0));
  char tmpl[] = "/tmp/engram_bench_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  {
    storage::SqliteStoreOptions o;
    o.synchronous = sync;
    auto store = *storage::OpenSqliteStore(dir + "/k.db", o);
    auto service = *server::KnowledgeService::Open(store.get(), {});
    const perception::PointCloud object = CategoryView(17, 99, 2000);
    for (auto _ : state) {
      auto r = service->TeachView("mug", object, "camera", false, "bench");
      benchmark::DoNotOptimize(r);
    }
  }
  std::filesystem::remove_all(dir);
  state.SetLabel(sync == storage::Synchronous::kFull     ? "synchronous=FULL"
                 : sync == storage::Synchronous::kNormal ? "synchronous=NORMAL"
                                                         : "synchronous=OFF");
}
BENCHMARK(BM_ServiceTeach)
    ->Arg(static_cast<int>(storage::Synchronous::kFull))
    ->Arg(static_cast<int>(storage::Synchronous::kNormal))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace engram::bench
