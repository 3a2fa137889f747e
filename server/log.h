// Structured logs: one JSON object per line on stderr.
//
// {"ts": "2019-05-20T12:00:00.123Z", "level": "info", "event": "request",
//  ...fields}. Lines from concurrent threads never interleave (one write per
// line under a mutex). Thread-safe.
#ifndef ENGRAM_SERVER_LOG_H_
#define ENGRAM_SERVER_LOG_H_

#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

namespace engram::server {

class Logger {
 public:
  explicit Logger(FILE* out = stderr) : out_(out) {}

  /// `level` is "debug", "info", "warn" or "error".
  void Log(const char* level, const char* event,
           nlohmann::json fields = nlohmann::json::object());
  void Info(const char* event,
            nlohmann::json fields = nlohmann::json::object()) {
    Log("info", event, std::move(fields));
  }
  void Error(const char* event,
             nlohmann::json fields = nlohmann::json::object()) {
    Log("error", event, std::move(fields));
  }

 private:
  FILE* out_;
  std::mutex mu_;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_LOG_H_
