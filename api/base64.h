// Base64 (RFC 4648, standard alphabet, with padding) for binary clouds.
//
// Decoding is strict: characters outside the alphabet, a length that is not
// a multiple of 4 (a truncated string) or bad padding are errors, never
// silently skipped. Pure functions: thread-safe.
#ifndef ENGRAM_API_BASE64_H_
#define ENGRAM_API_BASE64_H_

#include <string>
#include <string_view>

#include "common/status.h"

namespace engram::api {

std::string Base64Encode(std::string_view bytes);

/// InvalidArgument naming the byte offset of the first bad character, or
/// saying the length is not a multiple of 4 (truncated).
StatusOr<std::string> Base64Decode(std::string_view text);

}  // namespace engram::api

#endif  // ENGRAM_API_BASE64_H_
