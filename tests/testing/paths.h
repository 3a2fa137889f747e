// Where the test binaries find the source tree and the build tree.
//
// The two paths are compiled into one small library (tests/testing/paths.cc)
// rather than defined for every test file, so that the test objects do not
// depend on where the checkout lives: a clone in another folder reuses the
// compiler cache for all of them.
#ifndef ENGRAM_TESTS_TESTING_PATHS_H_
#define ENGRAM_TESTS_TESTING_PATHS_H_

#include <string>

namespace engram::testing {

/// The root of the source tree (the folder holding CMakeLists.txt).
const std::string& SourceDir();
/// The root of the build tree (server/engramd, tools/engram, web/dist).
const std::string& BinaryDir();

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_TESTING_PATHS_H_
