#include "server/http_request.h"

#include "common/check.h"

namespace engram::server {

const std::string& HttpRequest::param(size_t i) const {
  static const std::string* const kEmpty = new std::string();
  return i < params.size() ? params[i] : *kEmpty;
}

std::optional<std::string> HttpRequest::query_value(
    const std::string& name) const {
  auto it = query.find(name);
  if (it == query.end()) return std::nullopt;
  return it->second;
}

Reply JsonReply(int status, const api::Json& body) {
  return JsonReply(status, body, 0);
}

Reply JsonReply(int status, const api::Json& body, int64_t change) {
  return {status,
          body.dump(-1, ' ', false, api::Json::error_handler_t::replace),
          kJsonContentType, change};
}

void HandlerAdder::operator()(api::RouteId id, Handler handler) const {
  KS_CHECK(handlers_->emplace(id, std::move(handler)).second)
      << "two handlers for " << api::RouteFor(id).path;
}

int SuccessStatus(api::RouteId id) { return api::RouteFor(id).status; }

}  // namespace engram::server
