#include "api/errors.h"

#include <array>

#include "api/json_fields.h"

namespace engram::api {

int HttpStatusFor(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return 200;
    case StatusCode::kInvalidArgument:
    case StatusCode::kFailedPrecondition:
    case StatusCode::kOutOfRange:
      return 400;
    case StatusCode::kUnauthenticated:
      return 401;
    case StatusCode::kPermissionDenied:
      return 403;
    case StatusCode::kNotFound:
      return 404;
    case StatusCode::kAlreadyExists:
    case StatusCode::kAborted:
      return 409;
    case StatusCode::kResourceExhausted:
      return 413;
    case StatusCode::kCancelled:
      return 499;
    case StatusCode::kUnimplemented:
      return 501;
    case StatusCode::kUnavailable:
      return 503;
    case StatusCode::kDeadlineExceeded:
      return 504;
    case StatusCode::kUnknown:
    case StatusCode::kInternal:
    case StatusCode::kDataLoss:
      return 500;
  }
  return 500;
}

StatusCode CodeForHttpStatus(int http_status) {
  switch (http_status) {
    case 400:
      return StatusCode::kInvalidArgument;
    case 401:
      return StatusCode::kUnauthenticated;
    case 403:
      return StatusCode::kPermissionDenied;
    case 404:
    case 405:
      return StatusCode::kNotFound;
    case 408:
      return StatusCode::kDeadlineExceeded;
    case 409:
      return StatusCode::kAlreadyExists;
    case 413:
    case 429:
    case 431:
      return StatusCode::kResourceExhausted;
    case 415:
      return StatusCode::kInvalidArgument;
    case 499:
      return StatusCode::kCancelled;
    case 501:
      return StatusCode::kUnimplemented;
    case 503:
      return StatusCode::kUnavailable;
    case 504:
      return StatusCode::kDeadlineExceeded;
    default:
      return http_status >= 200 && http_status < 300 ? StatusCode::kOk
                                                     : StatusCode::kUnknown;
  }
}

std::optional<StatusCode> ParseStatusCodeName(std::string_view name) {
  for (int i = 0; i <= static_cast<int>(StatusCode::kUnauthenticated); ++i) {
    const auto code = static_cast<StatusCode>(i);
    if (StatusCodeName(code) == name) return code;
  }
  return std::nullopt;
}

std::string ErrorBody(const Status& status) {
  Json body = {{"error",
                {{"code", std::string(StatusCodeName(status.code()))},
                 {"message", status.message()}}}};
  return body.dump(-1, ' ', false, Json::error_handler_t::replace);
}

Status StatusFromErrorBody(int http_status, std::string_view body) {
  StatusOr<Json> parsed = ParseJson(body);
  if (parsed.ok()) {
    const Json* error = Find(*parsed, "error");
    if (error != nullptr && error->is_object()) {
      const Json* code = Find(*error, "code");
      const Json* message = Find(*error, "message");
      if (code != nullptr && code->is_string()) {
        std::optional<StatusCode> c =
            ParseStatusCodeName(code->get_ref<const std::string&>());
        if (c && *c != StatusCode::kOk) {
          return Status(*c, message != nullptr && message->is_string()
                                ? message->get<std::string>()
                                : std::string());
        }
      }
    }
  }
  StatusCode code = CodeForHttpStatus(http_status);
  if (code == StatusCode::kOk) code = StatusCode::kUnknown;
  return Status(code, "HTTP " + std::to_string(http_status) + ": " +
                          std::string(body.substr(0, 200)));
}

}  // namespace engram::api
