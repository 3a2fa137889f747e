#include "server/log.h"

#include "common/clock.h"

namespace engram::server {

void Logger::Log(const char* level, const char* event, nlohmann::json fields) {
  nlohmann::json line = {
      {"ts", UtcNowIso8601()}, {"level", level}, {"event", event}};
  if (fields.is_object()) {
    for (auto it = fields.begin(); it != fields.end(); ++it) {
      line[it.key()] = std::move(it.value());
    }
  }
  std::string text =
      line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  text.push_back('\n');
  std::lock_guard<std::mutex> lock(mu_);
  std::fwrite(text.data(), 1, text.size(), out_);
  std::fflush(out_);
}

}  // namespace engram::server
