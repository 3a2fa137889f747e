#include "common/status.h"

#include <cstdio>
#include <cstdlib>

namespace engram {
namespace internal {

CheckFailure::CheckFailure(const char* condition, const char* file, int line) {
  stream_ << file << ":" << line << ": KS_CHECK failed: " << condition << " ";
}

CheckFailure::~CheckFailure() {
  std::fprintf(stderr, "%s\n", stream_.str().c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace internal

std::string_view StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "OK";
    case StatusCode::kCancelled:
      return "CANCELLED";
    case StatusCode::kUnknown:
      return "UNKNOWN";
    case StatusCode::kInvalidArgument:
      return "INVALID_ARGUMENT";
    case StatusCode::kDeadlineExceeded:
      return "DEADLINE_EXCEEDED";
    case StatusCode::kNotFound:
      return "NOT_FOUND";
    case StatusCode::kAlreadyExists:
      return "ALREADY_EXISTS";
    case StatusCode::kPermissionDenied:
      return "PERMISSION_DENIED";
    case StatusCode::kResourceExhausted:
      return "RESOURCE_EXHAUSTED";
    case StatusCode::kFailedPrecondition:
      return "FAILED_PRECONDITION";
    case StatusCode::kAborted:
      return "ABORTED";
    case StatusCode::kOutOfRange:
      return "OUT_OF_RANGE";
    case StatusCode::kUnimplemented:
      return "UNIMPLEMENTED";
    case StatusCode::kInternal:
      return "INTERNAL";
    case StatusCode::kUnavailable:
      return "UNAVAILABLE";
    case StatusCode::kDataLoss:
      return "DATA_LOSS";
    case StatusCode::kUnauthenticated:
      return "UNAUTHENTICATED";
  }
  return "UNKNOWN";
}

Status::Status(StatusCode code, std::string message)
    : code_(code), message_(std::move(message)) {
  KS_CHECK(code_ != StatusCode::kOk || message_.empty())
      << "an OK Status carries no message";
}

std::string Status::ToString() const {
  if (ok()) return "OK";
  std::string out(StatusCodeName(code_));
  out += ": ";
  out += message_;
  return out;
}

Status Status::WithContext(std::string_view prefix) const {
  if (ok()) return *this;
  std::string message(prefix);
  message += ": ";
  message += message_;
  return Status(code_, std::move(message));
}

#define ENGRAM_DEFINE_ERROR_(Name, code)                 \
  Status Name(std::string message) {                     \
    return Status(StatusCode::code, std::move(message)); \
  }
ENGRAM_DEFINE_ERROR_(CancelledError, kCancelled)
ENGRAM_DEFINE_ERROR_(UnknownError, kUnknown)
ENGRAM_DEFINE_ERROR_(InvalidArgumentError, kInvalidArgument)
ENGRAM_DEFINE_ERROR_(DeadlineExceededError, kDeadlineExceeded)
ENGRAM_DEFINE_ERROR_(NotFoundError, kNotFound)
ENGRAM_DEFINE_ERROR_(AlreadyExistsError, kAlreadyExists)
ENGRAM_DEFINE_ERROR_(PermissionDeniedError, kPermissionDenied)
ENGRAM_DEFINE_ERROR_(ResourceExhaustedError, kResourceExhausted)
ENGRAM_DEFINE_ERROR_(FailedPreconditionError, kFailedPrecondition)
ENGRAM_DEFINE_ERROR_(AbortedError, kAborted)
ENGRAM_DEFINE_ERROR_(OutOfRangeError, kOutOfRange)
ENGRAM_DEFINE_ERROR_(UnimplementedError, kUnimplemented)
ENGRAM_DEFINE_ERROR_(InternalError, kInternal)
ENGRAM_DEFINE_ERROR_(UnavailableError, kUnavailable)
ENGRAM_DEFINE_ERROR_(DataLossError, kDataLoss)
ENGRAM_DEFINE_ERROR_(UnauthenticatedError, kUnauthenticated)
#undef ENGRAM_DEFINE_ERROR_

}  // namespace engram
