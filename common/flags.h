// Flags: a small command-line parser shared by `engram` and `engramd`.
//
// Accepts `--name value`, `--name=value` and bare `--name` for the flags
// declared boolean; everything else is positional. Unknown flags are an
// InvalidArgument naming the flag, so typos never pass silently.
// Thread-compatible.
#ifndef ENGRAM_COMMON_FLAGS_H_
#define ENGRAM_COMMON_FLAGS_H_

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/status.h"

namespace engram {

class Flags {
 public:
  /// `value_flags` take a value, `bool_flags` do not. A flag may be repeated;
  /// Get returns the last value, GetAll every one.
  static StatusOr<Flags> Parse(const std::vector<std::string>& args,
                               const std::set<std::string>& value_flags,
                               const std::set<std::string>& bool_flags = {});

  const std::vector<std::string>& positional() const { return positional_; }
  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  std::optional<std::string> Get(const std::string& name) const;
  std::vector<std::string> GetAll(const std::string& name) const;
  std::string GetOr(const std::string& name, const std::string& fallback) const;
  /// InvalidArgument naming the flag when the value is not a number.
  StatusOr<long long> GetInt(const std::string& name, long long fallback) const;
  StatusOr<double> GetDouble(const std::string& name, double fallback) const;
  /// Parses "a,b,c,..." into exactly `n` finite numbers.
  StatusOr<std::vector<double>> GetDoubles(const std::string& name,
                                           size_t n) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::vector<std::string>> values_;
};

/// Parses a whole string as a finite double / an integer.
StatusOr<double> ParseDouble(const std::string& text);
StatusOr<long long> ParseInt(const std::string& text);

/// The items of a comma-separated list ("a,b,c"), empty items dropped: ""
/// and ",," give none.
std::vector<std::string> SplitCommaList(const std::string& text);

}  // namespace engram

#endif  // ENGRAM_COMMON_FLAGS_H_
