// A temporary directory for one test (or suite): made under /tmp with a
// unique name, removed with everything in it when the object goes. One
// class, so that every suite that writes files cleans up the same way.
// Thread-compatible.
#ifndef ENGRAM_TESTS_TESTING_TEMP_DIR_H_
#define ENGRAM_TESTS_TESTING_TEMP_DIR_H_

#include <stdlib.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "common/check.h"

namespace engram::testing {

class TempDir {
 public:
  /// Makes /tmp/PREFIX_XXXXXX (mkdtemp); a failure is a KS_CHECK.
  explicit TempDir(const std::string& prefix = "engram_test") {
    const std::string pattern = "/tmp/" + prefix + "_XXXXXX";
    std::vector<char> tmpl(pattern.begin(), pattern.end());
    tmpl.push_back('\0');
    const char* made = mkdtemp(tmpl.data());
    KS_CHECK(made != nullptr) << "mkdtemp failed";
    path_ = made;
  }
  /// Removes the directory and its contents; a failure to is ignored.
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  /// PATH/NAME.
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_TESTING_TEMP_DIR_H_
