// The rule for the names of categories, affordances, robots and tokens: 1
// to 64 characters of [A-Za-z0-9_.-] starting with a letter or digit. They
// appear in URL paths, logs and metrics, so quotes, slashes, spaces,
// control and non-ASCII characters are refused. The wire layer checks
// every name a request carries against it once (api::ValidateName, which
// also says what is wrong); the use cases take valid names as a
// precondition. Pure: thread-safe.
#ifndef ENGRAM_COMMON_NAMES_H_
#define ENGRAM_COMMON_NAMES_H_

#include <cstddef>
#include <string_view>

namespace engram {

inline constexpr size_t kMaxNameLength = 64;

/// Whether `c` may stand at position `i` of a name.
constexpr bool IsNameCharacter(char c, size_t i) {
  const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                     (c >= '0' && c <= '9');
  return alnum || (i > 0 && (c == '_' || c == '-' || c == '.'));
}

/// Whether `name` is a name by the rule above.
constexpr bool IsValidName(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameLength) return false;
  for (size_t i = 0; i < name.size(); ++i) {
    if (!IsNameCharacter(name[i], i)) return false;
  }
  return true;
}

}  // namespace engram

#endif  // ENGRAM_COMMON_NAMES_H_
