// Reading request JSON field by field, with errors that name the field.
//
// Every error is InvalidArgument and its message starts with the RFC 6901
// JSON pointer of the offending value ("/cloud/points/3/1: not a finite
// number"), so a client can tell exactly what to fix. Parsing never throws:
// nlohmann's exceptions are turned off here. Unknown fields are errors too,
// so that a misspelt option ("corection") is never silently ignored.
// Pure functions: thread-safe.
#ifndef ENGRAM_API_JSON_FIELDS_H_
#define ENGRAM_API_JSON_FIELDS_H_

#include <array>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "common/status.h"

namespace engram::api {

using Json = nlohmann::json;

/// Deepest nesting a request may have; deeper is InvalidArgument (a guard
/// against stack exhaustion, far above anything engram's messages need).
inline constexpr int kMaxJsonDepth = 32;

/// No bound on the number of values (answers a client reads, files).
inline constexpr size_t kAnyJsonValues = static_cast<size_t>(-1);

/// Parses a whole request body. InvalidArgument "body: invalid JSON at byte
/// N" (with nlohmann's reason) or "body: nesting deeper than 32".
/// ResourceExhausted "body: more than N JSON values" as soon as the document
/// has more than `max_values` values (every number, string, true, false,
/// null, array and object counts one): the parse stops there, so a body
/// never builds more than that (a DOM takes 16 to 100 bytes a value, for as
/// little as 2 bytes of body).
StatusOr<Json> ParseJson(std::string_view text,
                         size_t max_values = kAnyJsonValues);

/// `pointer` + "/" + `key`, with "~" and "/" escaped as RFC 6901 says.
std::string Child(const std::string& pointer, std::string_view key);
std::string Child(const std::string& pointer, size_t index);

/// The pointer for messages: "" (the whole document) is written "/".
std::string Where(const std::string& pointer);

/// A short name of the JSON type of `v` ("string", "number", "array", ...).
std::string_view TypeName(const Json& v);

/// InvalidArgument "<pointer>: <why>".
Status FieldError(const std::string& pointer, const std::string& why);

/// OK if `v` is an object whose keys are all in `allowed`.
Status ExpectObject(const Json& v, const std::string& pointer,
                    std::initializer_list<std::string_view> allowed);

/// The member `key` of object `obj`, or nullptr when absent (or null).
const Json* Find(const Json& obj, std::string_view key);

/// The bytes of a base64 string field `data` (nullptr when absent) named
/// `pointer`: InvalidArgument "<pointer>: required", "expected a base64
/// string, got <type>", or the decoder's reason.
StatusOr<std::string> DecodeBase64Field(const Json* data,
                                        const std::string& pointer);
StatusOr<std::string> GetString(const Json& obj, std::string_view key,
                                const std::string& pointer);
StatusOr<std::optional<std::string>> GetOptionalString(
    const Json& obj, std::string_view key, const std::string& pointer);
StatusOr<std::optional<bool>> GetOptionalBool(const Json& obj,
                                              std::string_view key,
                                              const std::string& pointer);
/// A finite number.
StatusOr<double> GetNumber(const Json& obj, std::string_view key,
                           const std::string& pointer);
StatusOr<std::optional<double>> GetOptionalNumber(const Json& obj,
                                                  std::string_view key,
                                                  const std::string& pointer);
/// An integer in [lo, hi].
StatusOr<std::optional<int64_t>> GetOptionalInt(const Json& obj,
                                                std::string_view key,
                                                const std::string& pointer,
                                                int64_t lo, int64_t hi);
StatusOr<int64_t> GetInt(const Json& obj, std::string_view key,
                         const std::string& pointer, int64_t lo, int64_t hi);

/// `v` itself as a finite number / an array of exactly N finite numbers.
StatusOr<double> AsNumber(const Json& v, const std::string& pointer);
template <size_t N>
StatusOr<std::array<double, N>> AsVector(const Json& v,
                                         const std::string& pointer) {
  if (!v.is_array()) {
    return FieldError(pointer, "expected an array of " + std::to_string(N) +
                                   " numbers, got " + std::string(TypeName(v)));
  }
  if (v.size() != N) {
    return FieldError(pointer, "expected " + std::to_string(N) +
                                   " numbers, got " + std::to_string(v.size()));
  }
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i) {
    ASSIGN_OR_RETURN(out[i], AsNumber(v[i], Child(pointer, i)));
  }
  return out;
}

template <size_t N>
StatusOr<std::array<double, N>> GetVector(const Json& obj, std::string_view key,
                                          const std::string& pointer) {
  const Json* v = Find(obj, key);
  if (v == nullptr) return FieldError(Child(pointer, key), "required");
  return AsVector<N>(*v, Child(pointer, key));
}

template <size_t N>
StatusOr<std::optional<std::array<double, N>>> GetOptionalVector(
    const Json& obj, std::string_view key, const std::string& pointer) {
  const Json* v = Find(obj, key);
  if (v == nullptr) return std::optional<std::array<double, N>>();
  ASSIGN_OR_RETURN(auto out, AsVector<N>(*v, Child(pointer, key)));
  return std::optional<std::array<double, N>>(out);
}

}  // namespace engram::api

#endif  // ENGRAM_API_JSON_FIELDS_H_
