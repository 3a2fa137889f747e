#include "tools/eval/view_index.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>

namespace engram::eval {
namespace {

namespace fs = std::filesystem;

bool IsViewFile(const fs::path& p) {
  const std::string ext = p.extension().string();
  return ext == ".pcd" || ext == ".ply";
}

bool AllDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
}

}  // namespace

StatusOr<std::string> FlatCategoryOf(const std::string& file_name) {
  const std::string stem = fs::path(file_name).stem().string();
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t us = stem.find('_', start);
    fields.push_back(stem.substr(start, us - start));
    if (us == std::string::npos) break;
    start = us + 1;
  }
  if (fields.size() < 4 || !AllDigits(fields[fields.size() - 1]) ||
      !AllDigits(fields[fields.size() - 2]) ||
      !AllDigits(fields[fields.size() - 3])) {
    return InvalidArgumentError(file_name +
                                ": expected CATEGORY_INSTANCE_SEQ_FRAME");
  }
  std::string category = fields[0];
  for (size_t i = 1; i + 3 < fields.size(); ++i) category += "_" + fields[i];
  if (category.empty()) {
    return InvalidArgumentError(file_name + ": empty category");
  }
  return category;
}

StatusOr<ViewIndex> IndexViews(const std::string& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    return NotFoundError(root + ": not a directory");
  }
  std::vector<fs::path> top_files, top_dirs;
  for (const auto& entry : fs::directory_iterator(root, ec)) {
    if (entry.is_directory()) {
      top_dirs.push_back(entry.path());
    } else if (entry.is_regular_file() && IsViewFile(entry.path())) {
      top_files.push_back(entry.path());
    }
  }
  if (ec) return NotFoundError(root + ": " + ec.message());
  std::map<std::string, std::vector<std::string>> by_category;
  ViewIndex index;
  if (!top_dirs.empty()) {
    index.layout = "folders";
    for (const fs::path& dir : top_dirs) {
      std::vector<std::string> files;
      for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
        if (entry.is_regular_file() && IsViewFile(entry.path())) {
          files.push_back(entry.path().string());
        }
      }
      if (!files.empty()) {
        by_category[dir.filename().string()] = std::move(files);
      }
    }
  } else {
    index.layout = "flat";
    for (const fs::path& file : top_files) {
      ASSIGN_OR_RETURN(const std::string category,
                       FlatCategoryOf(file.filename().string()));
      by_category[category].push_back(file.string());
    }
  }
  if (by_category.empty()) {
    return InvalidArgumentError(root + ": no .pcd or .ply views found");
  }
  std::vector<std::pair<std::string, size_t>> all;
  for (auto& [category, files] : by_category) {
    index.categories.push_back(category);
    for (auto& f : files)
      all.emplace_back(std::move(f), index.categories.size() - 1);
  }
  std::sort(all.begin(), all.end());
  index.views_of.resize(index.categories.size());
  for (size_t i = 0; i < all.size(); ++i) {
    index.paths.push_back(all[i].first);
    index.category_of.push_back(all[i].second);
    index.views_of[all[i].second].push_back(i);
  }
  return index;
}

}  // namespace engram::eval
