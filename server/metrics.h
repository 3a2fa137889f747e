// Metrics: request counts, latencies and errors in Prometheus text format.
//
// Counted per route *pattern* ("/v1/categories/{name}/views"), not per
// path, so that names never blow up the label set. Latency histograms have
// fixed buckets from 0.5 ms to 10 s. Knowledge counts are passed in at
// render time (they live in the KnowledgeService). Thread-safe (one mutex;
// an update is a few additions).
#ifndef ENGRAM_SERVER_METRICS_H_
#define ENGRAM_SERVER_METRICS_H_

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include "server/knowledge_summary.h"

namespace engram::server {

class Metrics {
 public:
  static constexpr std::array<double, 14> kBuckets = {
      0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05,
      0.1,    0.2,   0.5,   1.0,   2.0,  5.0,  10.0};

  /// Records one finished request; `error_code` is the Status code name for
  /// 4xx/5xx answers ("" otherwise).
  void Record(const std::string& method, const std::string& route,
              int http_status, const std::string& error_code, double seconds);

  /// The exposition text (version 0.0.4).
  std::string Render(const KnowledgeSummary& knowledge, size_t tokens,
                     double uptime_seconds) const;

 private:
  struct Histogram {
    std::array<uint64_t, kBuckets.size()> counts{};
    uint64_t count = 0;
    double sum = 0;
  };
  mutable std::mutex mu_;
  std::map<std::tuple<std::string, std::string, int>, uint64_t> requests_;
  std::map<std::pair<std::string, std::string>, Histogram> latency_;
  std::map<std::string, uint64_t> errors_;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_METRICS_H_
