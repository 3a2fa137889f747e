#include "api/json_fields.h"

#include <cmath>
#include <vector>

#include "api/base64.h"

namespace engram::api {
namespace {

// Wraps nlohmann's DOM builder to record where parsing failed and to bound
// the nesting depth and the number of values, without exceptions. Each
// value is counted before the DOM builder sees it, so refusing the one past
// the budget stops the parse with at most `max_values` values built.
class BoundedSax {
 public:
  BoundedSax(Json& out, size_t max_values)
      : dom_(out, false), max_values_(max_values) {}

  bool null() { return Count() && dom_.null(); }
  bool boolean(bool v) { return Count() && dom_.boolean(v); }
  bool number_integer(Json::number_integer_t v) {
    return Count() && dom_.number_integer(v);
  }
  bool number_unsigned(Json::number_unsigned_t v) {
    return Count() && dom_.number_unsigned(v);
  }
  bool number_float(Json::number_float_t v, const Json::string_t& s) {
    return Count() && dom_.number_float(v, s);
  }
  bool string(Json::string_t& v) { return Count() && dom_.string(v); }
  bool binary(Json::binary_t& v) { return Count() && dom_.binary(v); }
  bool start_object(std::size_t n) {
    return Count() && Enter() && dom_.start_object(n);
  }
  bool key(Json::string_t& v) { return dom_.key(v); }
  bool end_object() {
    --depth_;
    return dom_.end_object();
  }
  bool start_array(std::size_t n) {
    return Count() && Enter() && dom_.start_array(n);
  }
  bool end_array() {
    --depth_;
    return dom_.end_array();
  }
  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const nlohmann::detail::exception& ex) {
    error_ = "body: invalid JSON at byte " + std::to_string(position) + " (" +
             ex.what() + ")";
    return false;
  }

  const std::string& error() const { return error_; }
  bool over_budget() const { return values_ > max_values_; }

 private:
  bool Count() {
    if (++values_ > max_values_) {
      error_ =
          "body: more than " + std::to_string(max_values_) + " JSON values";
      return false;
    }
    return true;
  }
  bool Enter() {
    if (++depth_ > kMaxJsonDepth) {
      error_ = "body: nesting deeper than " + std::to_string(kMaxJsonDepth);
      return false;
    }
    return true;
  }

  nlohmann::detail::json_sax_dom_parser<Json> dom_;
  const size_t max_values_;
  size_t values_ = 0;
  int depth_ = 0;
  std::string error_;
};

}  // namespace

StatusOr<Json> ParseJson(std::string_view text, size_t max_values) {
  Json out;
  BoundedSax sax(out, max_values);
  const bool ok = Json::sax_parse(text.begin(), text.end(), &sax,
                                  Json::input_format_t::json, true, false);
  if (!ok && sax.over_budget()) return ResourceExhaustedError(sax.error());
  if (!ok) {
    return InvalidArgumentError(sax.error().empty() ? "body: invalid JSON"
                                                    : sax.error());
  }
  return out;
}

std::string Child(const std::string& pointer, std::string_view key) {
  std::string out = pointer;
  out.push_back('/');
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::string Child(const std::string& pointer, size_t index) {
  return pointer + "/" + std::to_string(index);
}

std::string Where(const std::string& pointer) {
  return pointer.empty() ? "/" : pointer;
}

std::string_view TypeName(const Json& v) {
  switch (v.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::object:
      return "object";
    case Json::value_t::array:
      return "array";
    case Json::value_t::string:
      return "string";
    case Json::value_t::boolean:
      return "boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return "number";
    default:
      return "value";
  }
}

Status FieldError(const std::string& pointer, const std::string& why) {
  return InvalidArgumentError(Where(pointer) + ": " + why);
}

Status ExpectObject(const Json& v, const std::string& pointer,
                    std::initializer_list<std::string_view> allowed) {
  if (!v.is_object()) {
    return FieldError(pointer,
                      "expected an object, got " + std::string(TypeName(v)));
  }
  for (auto it = v.begin(); it != v.end(); ++it) {
    bool known = false;
    for (std::string_view a : allowed) known = known || a == it.key();
    if (!known) return FieldError(Child(pointer, it.key()), "unknown field");
  }
  return OkStatus();
}

const Json* Find(const Json& obj, std::string_view key) {
  if (!obj.is_object()) return nullptr;
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return nullptr;
  return &*it;
}

StatusOr<std::optional<std::string>> GetOptionalString(
    const Json& obj, std::string_view key, const std::string& pointer) {
  const Json* v = Find(obj, key);
  if (v == nullptr) return std::optional<std::string>();
  if (!v->is_string()) {
    return FieldError(Child(pointer, key),
                      "expected a string, got " + std::string(TypeName(*v)));
  }
  return std::optional<std::string>(v->get_ref<const std::string&>());
}

StatusOr<std::string> GetString(const Json& obj, std::string_view key,
                                const std::string& pointer) {
  ASSIGN_OR_RETURN(std::optional<std::string> s,
                   GetOptionalString(obj, key, pointer));
  if (!s) return FieldError(Child(pointer, key), "required");
  return *std::move(s);
}

StatusOr<std::optional<bool>> GetOptionalBool(const Json& obj,
                                              std::string_view key,
                                              const std::string& pointer) {
  const Json* v = Find(obj, key);
  if (v == nullptr) return std::optional<bool>();
  if (!v->is_boolean()) {
    return FieldError(Child(pointer, key), "expected true or false, got " +
                                               std::string(TypeName(*v)));
  }
  return std::optional<bool>(v->get<bool>());
}

StatusOr<double> AsNumber(const Json& v, const std::string& pointer) {
  if (!v.is_number()) {
    return FieldError(pointer,
                      "expected a number, got " + std::string(TypeName(v)));
  }
  const double d = v.get<double>();
  if (!std::isfinite(d)) return FieldError(pointer, "not a finite number");
  return d;
}

StatusOr<std::optional<double>> GetOptionalNumber(const Json& obj,
                                                  std::string_view key,
                                                  const std::string& pointer) {
  const Json* v = Find(obj, key);
  if (v == nullptr) return std::optional<double>();
  ASSIGN_OR_RETURN(const double d, AsNumber(*v, Child(pointer, key)));
  return std::optional<double>(d);
}

StatusOr<double> GetNumber(const Json& obj, std::string_view key,
                           const std::string& pointer) {
  ASSIGN_OR_RETURN(std::optional<double> d,
                   GetOptionalNumber(obj, key, pointer));
  if (!d) return FieldError(Child(pointer, key), "required");
  return *d;
}

StatusOr<std::optional<int64_t>> GetOptionalInt(const Json& obj,
                                                std::string_view key,
                                                const std::string& pointer,
                                                int64_t lo, int64_t hi) {
  const Json* v = Find(obj, key);
  if (v == nullptr) return std::optional<int64_t>();
  const std::string where = Child(pointer, key);
  if (!v->is_number_integer()) {
    return FieldError(where,
                      "expected an integer, got " + std::string(TypeName(*v)));
  }
  const bool negative = v->is_number_integer() && !v->is_number_unsigned() &&
                        v->get<int64_t>() < 0;
  if (!negative && v->is_number_unsigned() &&
      v->get<uint64_t>() > static_cast<uint64_t>(hi)) {
    return FieldError(where, "must be at most " + std::to_string(hi));
  }
  const int64_t i = v->get<int64_t>();
  if (i < lo || i > hi) {
    return FieldError(where, "must be in [" + std::to_string(lo) + ", " +
                                 std::to_string(hi) + "]");
  }
  return std::optional<int64_t>(i);
}

StatusOr<int64_t> GetInt(const Json& obj, std::string_view key,
                         const std::string& pointer, int64_t lo, int64_t hi) {
  ASSIGN_OR_RETURN(std::optional<int64_t> i,
                   GetOptionalInt(obj, key, pointer, lo, hi));
  if (!i) return FieldError(Child(pointer, key), "required");
  return *i;
}

StatusOr<std::string> DecodeBase64Field(const Json* data,
                                        const std::string& pointer) {
  if (data == nullptr) return FieldError(pointer, "required");
  if (!data->is_string()) {
    return FieldError(pointer, "expected a base64 string, got " +
                                   std::string(TypeName(*data)));
  }
  StatusOr<std::string> bytes =
      Base64Decode(data->get_ref<const std::string&>());
  if (!bytes.ok()) return FieldError(pointer, bytes.status().message());
  return bytes;
}

}  // namespace engram::api
