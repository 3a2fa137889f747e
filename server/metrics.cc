#include "server/metrics.h"

#include <cstdio>
#include <sstream>

namespace engram::server {
namespace {

std::string Labels(const std::string& method, const std::string& route) {
  return "method=\"" + method + "\",route=\"" + route + "\"";
}

std::string Number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

void Metrics::Record(const std::string& method, const std::string& route,
                     int http_status, const std::string& error_code,
                     double seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  ++requests_[{method, route, http_status}];
  Histogram& h = latency_[{method, route}];
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++h.counts[i];
  }
  ++h.count;
  h.sum += seconds;
  if (!error_code.empty()) ++errors_[error_code];
}

std::string Metrics::Render(const KnowledgeSummary& k, size_t tokens,
                            double uptime_seconds) const {
  std::ostringstream out;
  std::lock_guard<std::mutex> lock(mu_);
  out << "# HELP engram_http_requests_total HTTP requests answered.\n"
         "# TYPE engram_http_requests_total counter\n";
  for (const auto& [key, n] : requests_) {
    const auto& [method, route, status] = key;
    out << "engram_http_requests_total{" << Labels(method, route)
        << ",status=\"" << status << "\"} " << n << "\n";
  }
  out << "# HELP engram_http_request_duration_seconds Time from request "
         "received to answer written.\n"
         "# TYPE engram_http_request_duration_seconds histogram\n";
  for (const auto& [key, h] : latency_) {
    const std::string labels = Labels(key.first, key.second);
    for (size_t i = 0; i < kBuckets.size(); ++i) {
      out << "engram_http_request_duration_seconds_bucket{" << labels
          << ",le=\"" << Number(kBuckets[i]) << "\"} " << h.counts[i] << "\n";
    }
    out << "engram_http_request_duration_seconds_bucket{" << labels
        << ",le=\"+Inf\"} " << h.count << "\n";
    out << "engram_http_request_duration_seconds_sum{" << labels << "} "
        << Number(h.sum) << "\n";
    out << "engram_http_request_duration_seconds_count{" << labels << "} "
        << h.count << "\n";
  }
  out << "# HELP engram_http_errors_total Failed requests by error code.\n"
         "# TYPE engram_http_errors_total counter\n";
  for (const auto& [code, n] : errors_) {
    out << "engram_http_errors_total{code=\"" << code << "\"} " << n << "\n";
  }
  auto gauge = [&out](const char* name, const char* help, double v) {
    out << "# HELP " << name << " " << help << "\n# TYPE " << name << " gauge\n"
        << name << " " << Number(v) << "\n";
  };
  gauge("engram_knowledge_categories", "Object categories known.",
        static_cast<double>(k.categories));
  gauge("engram_knowledge_views", "Views taught, over all categories.",
        static_cast<double>(k.views));
  gauge("engram_knowledge_corrections", "Views that corrected an answer.",
        static_cast<double>(k.corrections));
  gauge("engram_knowledge_affordance_instances", "Affordance instances stored.",
        static_cast<double>(k.affordance_instances));
  gauge("engram_knowledge_grasp_templates", "Grasp templates stored.",
        static_cast<double>(k.grasp_templates));
  gauge("engram_tokens", "Bearer tokens configured.",
        static_cast<double>(tokens));
  gauge("engram_uptime_seconds", "Seconds since the server started.",
        uptime_seconds);
  return out.str();
}

}  // namespace engram::server
