// Where the real data of ../shared/data lives, if it is there at all.
//
// Tests that use it call SharedDataPath("views/good/milk.pcd") and skip with
// a message when it returns nothing: the suite must pass without the data.
#ifndef ENGRAM_TESTS_TESTING_SHARED_DATA_H_
#define ENGRAM_TESTS_TESTING_SHARED_DATA_H_

#include <sys/stat.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "tests/testing/paths.h"

namespace engram::testing {

/// ENGRAM_SHARED_DATA if set, else ../shared/data beside the source tree.
inline std::string SharedDataRoot() {
  if (const char* env = std::getenv("ENGRAM_SHARED_DATA")) return env;
  return ::engram::testing::SourceDir() + "/../shared/data";
}

/// The full path of `relative` under the shared data, if it exists.
inline std::optional<std::string> SharedDataPath(const std::string& relative) {
  const std::string path = SharedDataRoot() + "/" + relative;
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return std::nullopt;
  return path;
}

}  // namespace engram::testing

#define SKIP_WITHOUT_SHARED_DATA(var, relative)                             \
  auto var##_opt = ::engram::testing::SharedDataPath(relative);             \
  if (!var##_opt) {                                                         \
    GTEST_SKIP() << "shared data not found: "                               \
                 << ::engram::testing::SharedDataRoot() << "/" << relative  \
                 << " (set ENGRAM_SHARED_DATA or put ../shared beside the " \
                    "checkout)";                                            \
  }                                                                         \
  const std::string var = *var##_opt

#endif  // ENGRAM_TESTS_TESTING_SHARED_DATA_H_
