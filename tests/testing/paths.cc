#include "tests/testing/paths.h"

namespace engram::testing {

const std::string& SourceDir() {
  static const std::string* dir = new std::string(ENGRAM_SOURCE_DIR);
  return *dir;
}

const std::string& BinaryDir() {
  static const std::string* dir = new std::string(ENGRAM_BINARY_DIR);
  return *dir;
}

}  // namespace engram::testing
