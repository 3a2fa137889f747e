// The layering checker: which folder of the tree may include which other
// folder and which third-party library, checked over every .h/.cc file by
// following #include lines. A quoted (or angled) include that names a file
// under the root is a project include and is followed transitively, so a
// header of an allowed folder that itself includes something forbidden is
// caught too ("through a header"). It reads files only (no compiler, no
// library), so it sees every #include line, including ones inside #if
// blocks. Thread-compatible: a LayerTable is a value; CheckLayering keeps no
// state between calls.
#ifndef ENGRAM_TESTS_TESTING_LAYERING_H_
#define ENGRAM_TESTS_TESTING_LAYERING_H_

#include <map>
#include <string>
#include <vector>

#include "common/status.h"

namespace engram::testing {

/// A third-party library, recognised by its headers: an include <P> belongs
/// to it when P equals one of `headers` or, for an entry that ends in '/',
/// starts with it ("Eigen/", "sqlite3.h").
struct Library {
  std::string name;
  std::vector<std::string> headers;
};

/// What the files of one folder (a path relative to the root, "common",
/// "clients/cpp") may include, besides their own folder and the standard
/// C++/C and OS headers (<vector>, <time.h>, <sys/stat.h>, <immintrin.h>),
/// which every folder may include.
struct LayerRule {
  std::string folder;
  /// Project folders this one may include.
  std::vector<std::string> folders;
  /// Library names (Library::name) this folder may include anywhere.
  std::vector<std::string> libraries;
  /// Library names this folder may include only directly in its .cc files
  /// (not in its headers, nor through a header it includes).
  std::vector<std::string> cc_only_libraries;
  /// Every project folder may be included except `forbidden_folders`.
  bool any_folder = false;
  std::vector<std::string> forbidden_folders;
  /// Every header may be included, libraries the table does not know too.
  bool any_library = false;
};

/// The whole policy. A file belongs to the rule with the longest folder that
/// holds it ("clients/cpp/examples/x.cc" to "clients/cpp").
struct LayerTable {
  std::vector<Library> libraries;
  std::vector<LayerRule> layers;
  /// Directories not scanned: a top-level directory whose name starts with
  /// one of `skipped_top_level_prefixes` ("build" skips build/ and
  /// build-foo/), and any directory named in `skipped_dir_names`
  /// ("node_modules"). Hidden directories are never scanned.
  std::vector<std::string> skipped_top_level_prefixes;
  std::vector<std::string> skipped_dir_names;
};

/// One broken rule. `chain` runs from the file checked to what it must not
/// include: "api/c.h:1", "common/d.h:3", "<Eigen/Core>" (each hop is the
/// file and line of the #include that leads on).
struct Violation {
  std::string file;  // relative to the root
  int line = 0;      // of the first hop in `file`; 0 for the file itself
  std::vector<std::string> chain;
  std::string rule;  // "api/ may not include Eigen"

  /// "api/c.h:1 -> common/d.h:3 -> <Eigen/Core>: api/ may not include Eigen".
  std::string Message() const;
};

struct LayeringReport {
  /// Sorted by file, then line, then message.
  std::vector<Violation> violations;
  /// How many .h/.cc files each rule's folder holds (and were checked).
  std::map<std::string, int> files_per_folder;
  /// Include edges followed in all (so a caller can tell the walk happened).
  int includes_followed = 0;
};

/// Scans every .h/.hpp/.cc/.cpp file under `root` (but skipped directories),
/// and checks it, and every project header it reaches, against `table`.
/// Violations are:
///  - a file in no folder of the table ("is in no folder of the layer table");
///  - a quoted include that names no file under the root ("resolves to no
///    file under the root");
///  - an include of a project folder the file's rule does not allow
///    ("common/ may not include perception/");
///  - an include of a library it does not allow ("api/ may not include
///    Eigen"), or of a .cc-only library in a header or through one
///    ("perception/ may include PCL only in its .cc files");
///  - an angled include that is neither a standard header nor a library of
///    the table, in a folder without any_library ("<foo.h> is in no library
///    of the layer table").
/// A file's own folder's headers are not followed from it (each is checked
/// on its own), nor is a forbidden include: each break is told once, where
/// it happens, and once more for each other folder's file it leaks into.
/// Errors: NOT_FOUND if `root` is not a directory; INVALID_ARGUMENT if a
/// rule names a library the table does not define.
StatusOr<LayeringReport> CheckLayering(const std::string& root,
                                       const LayerTable& table);

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_TESTING_LAYERING_H_
