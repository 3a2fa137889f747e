// ViewIndex: the labelled object views of a dataset directory, found on disk.
//
// Three layouts are recognised (the first that matches):
//  - one folder per category, each holding the views directly or in
//    instance folders, as the Washington RGB-D Object Dataset and
//    `engram datagen` lay them out: <root>/<category>/.../*.pcd;
//  - a flat folder of CATEGORY_INSTANCE_SEQ_FRAME.pcd files (the category
//    may contain underscores: the last three fields are numbers), as in
//    ../shared/data/views/washington.
// Files are .pcd or .ply; anything else (ground-truth .json) is ignored.
// Everything is sorted by path, so the index, and every experiment seeded
// on it, is the same on every machine. Thread-compatible value type.
#ifndef ENGRAM_TOOLS_EVAL_VIEW_INDEX_H_
#define ENGRAM_TOOLS_EVAL_VIEW_INDEX_H_

#include <string>
#include <vector>

#include "common/status.h"

namespace engram::eval {

struct ViewIndex {
  /// Sorted category names.
  std::vector<std::string> categories;
  /// All view files, sorted by path; views[i] is of category category_of[i].
  std::vector<std::string> paths;
  std::vector<size_t> category_of;
  /// The view ids of each category (ascending).
  std::vector<std::vector<size_t>> views_of;
  /// "folders" or "flat".
  std::string layout;
};

/// Scans `root`. NotFound if it is not a directory; InvalidArgument if it
/// holds no view, or (flat layout) a file whose name does not end in
/// _INSTANCE_SEQ_FRAME (the message names the file).
StatusOr<ViewIndex> IndexViews(const std::string& root);

/// The category of a flat-layout file name ("coffee_mug_2_1_122.pcd" ->
/// "coffee_mug"); InvalidArgument when the name does not fit.
StatusOr<std::string> FlatCategoryOf(const std::string& file_name);

}  // namespace engram::eval

#endif  // ENGRAM_TOOLS_EVAL_VIEW_INDEX_H_
