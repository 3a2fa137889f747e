// The error body of every failed request, and the one table from StatusCode
// to HTTP status.
//
// Body: {"error": {"code": "INVALID_ARGUMENT", "message": "/cloud: ..."}}.
// The server writes it; the C++ client reads it back into the same Status, so
// a caller sees one error type whichever side failed. Pure: thread-safe.
#ifndef ENGRAM_API_ERRORS_H_
#define ENGRAM_API_ERRORS_H_

#include <optional>
#include <string>
#include <string_view>

#include "common/status.h"

namespace engram::api {

/// INVALID_ARGUMENT/FAILED_PRECONDITION/OUT_OF_RANGE 400, UNAUTHENTICATED
/// 401, PERMISSION_DENIED 403, NOT_FOUND 404, ALREADY_EXISTS/ABORTED 409,
/// RESOURCE_EXHAUSTED 413, CANCELLED 499, UNIMPLEMENTED 501, UNAVAILABLE 503,
/// DEADLINE_EXCEEDED 504, everything else 500.
int HttpStatusFor(StatusCode code);

/// The code a bare HTTP status stands for when a body carries none (e.g. a
/// proxy's 502): the inverse of HttpStatusFor where it is one-to-one.
StatusCode CodeForHttpStatus(int http_status);

/// "INVALID_ARGUMENT" -> kInvalidArgument; nullopt for an unknown name.
std::optional<StatusCode> ParseStatusCodeName(std::string_view name);

/// The JSON error body for `status` (@pre !status.ok()).
std::string ErrorBody(const Status& status);

/// Reads an error body back; a body that is not one gives a Status from the
/// HTTP status alone, with the body's start as the message.
Status StatusFromErrorBody(int http_status, std::string_view body);

}  // namespace engram::api

#endif  // ENGRAM_API_ERRORS_H_
