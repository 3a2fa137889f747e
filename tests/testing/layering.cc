#include "tests/testing/layering.h"

#include <algorithm>
#include <deque>
#include <filesystem>
#include <fstream>
#include <set>
#include <system_error>
#include <tuple>
#include <utility>

namespace engram::testing {
namespace {

namespace fs = std::filesystem;

struct Include {
  int line = 0;
  std::string path;  // between the quotes or brackets
  bool angled = false;
};

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

bool IsSource(const std::string& path) {
  return EndsWith(path, ".h") || EndsWith(path, ".hpp") ||
         EndsWith(path, ".cc") || EndsWith(path, ".cpp");
}

bool IsHeader(const std::string& path) {
  return EndsWith(path, ".h") || EndsWith(path, ".hpp");
}

// The standard C++ and C headers, POSIX and Linux system headers, and the
// compiler's intrinsics: what the toolchain and the OS provide, as opposed
// to a third-party library.
bool IsStandardHeader(const std::string& h) {
  // <vector>, <cstdint>, <filesystem>: C++ standard headers carry no
  // extension and no directory.
  if (h.find('.') == std::string::npos && h.find('/') == std::string::npos) {
    return true;
  }
  static const std::set<std::string> kSystem = {
      // C standard library.
      "assert.h", "complex.h", "ctype.h", "errno.h", "fenv.h", "float.h",
      "inttypes.h", "iso646.h", "limits.h", "locale.h", "math.h", "setjmp.h",
      "signal.h", "stdalign.h", "stdarg.h", "stdatomic.h", "stdbool.h",
      "stddef.h", "stdint.h", "stdio.h", "stdlib.h", "string.h", "tgmath.h",
      "threads.h", "time.h", "uchar.h", "wchar.h", "wctype.h",
      // POSIX and glibc.
      "aio.h", "dirent.h", "dlfcn.h", "execinfo.h", "fcntl.h", "fnmatch.h",
      "glob.h", "grp.h", "iconv.h", "langinfo.h", "libgen.h", "malloc.h",
      "netdb.h", "poll.h", "pthread.h", "pwd.h", "regex.h", "sched.h",
      "semaphore.h", "spawn.h", "strings.h", "syslog.h", "termios.h",
      "unistd.h", "utime.h", "wordexp.h",
      // Compiler intrinsics.
      "cpuid.h", "arm_neon.h"};
  if (kSystem.count(h) > 0) return true;
  for (const char* dir : {"sys/", "arpa/", "net/", "netinet/", "linux/"}) {
    if (StartsWith(h, dir)) return true;
  }
  // <immintrin.h>, <x86intrin.h>, <xmmintrin.h>, ...
  return h.find('/') == std::string::npos && EndsWith(h, "intrin.h");
}

const Library* LibraryOf(const LayerTable& table, const std::string& header) {
  for (const Library& lib : table.libraries) {
    for (const std::string& h : lib.headers) {
      if (EndsWith(h, "/") ? StartsWith(header, h) : header == h) return &lib;
    }
  }
  return nullptr;
}

// The rule with the longest folder holding `path`, or null.
const LayerRule* RuleOf(const LayerTable& table, const std::string& path) {
  const LayerRule* best = nullptr;
  for (const LayerRule& rule : table.layers) {
    if (StartsWith(path, rule.folder + "/") &&
        (best == nullptr || rule.folder.size() > best->folder.size())) {
      best = &rule;
    }
  }
  return best;
}

// The folder a project file counts as: its rule's, or else its top-level
// directory (which the table does not list).
std::string FolderOf(const LayerTable& table, const std::string& path) {
  if (const LayerRule* rule = RuleOf(table, path)) return rule->folder;
  return path.substr(0, path.find('/'));
}

bool InFolder(const std::string& folder, const std::string& parent) {
  return folder == parent || StartsWith(folder, parent + "/");
}

std::vector<Include> ReadIncludes(const std::string& file) {
  std::vector<Include> out;
  std::ifstream in(file);
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    size_t i = text.find_first_not_of(" \t");
    if (i == std::string::npos || text[i] != '#') continue;
    i = text.find_first_not_of(" \t", i + 1);
    if (i == std::string::npos || text.compare(i, 7, "include") != 0) continue;
    i = text.find_first_not_of(" \t", i + 7);
    if (i == std::string::npos || (text[i] != '<' && text[i] != '"')) continue;
    const bool angled = text[i] == '<';
    const size_t end = text.find(angled ? '>' : '"', i + 1);
    if (end == std::string::npos) continue;
    out.push_back({number, text.substr(i + 1, end - i - 1), angled});
  }
  return out;
}

// The checker over one root: files, their includes (read once), and the
// violations found.
class Checker {
 public:
  Checker(std::string root, const LayerTable& table)
      : root_(std::move(root)), table_(table) {}

  // Every source file under the root, relative, sorted.
  std::vector<std::string> Scan() const {
    std::vector<std::string> files;
    std::error_code ec;
    fs::recursive_directory_iterator it(root_, ec), end;
    for (; !ec && it != end; it.increment(ec)) {
      const fs::path& p = it->path();
      const std::string name = p.filename().string();
      if (it->is_directory(ec)) {
        const bool top = it.depth() == 0;
        bool skip =
            StartsWith(name, ".") || Contains(table_.skipped_dir_names, name);
        for (const std::string& prefix : table_.skipped_top_level_prefixes) {
          skip = skip || (top && StartsWith(name, prefix));
        }
        if (skip) it.disable_recursion_pending();
        continue;
      }
      if (!it->is_regular_file(ec) || !IsSource(name)) continue;
      files.push_back(fs::relative(p, root_).generic_string());
    }
    std::sort(files.begin(), files.end());
    return files;
  }

  void Check(const std::string& origin, LayeringReport& report) {
    const LayerRule* rule = RuleOf(table_, origin);
    if (rule == nullptr) {
      report.violations.push_back(
          {origin, 0, {origin}, "is in no folder of the layer table"});
      return;
    }
    ++report.files_per_folder[rule->folder];
    const bool origin_is_cc = !IsHeader(origin);
    // Breadth first, so that each break is told along its shortest chain.
    struct Step {
      std::string file;
      std::vector<std::string> chain;  // hops before `file`
      int first_line;                  // of the first hop in origin
    };
    std::deque<Step> queue = {{origin, {}, 0}};
    std::set<std::string> seen = {origin};
    while (!queue.empty()) {
      const Step step = queue.front();
      queue.pop_front();
      const bool direct = step.file == origin;
      for (const Include& inc : Includes(step.file)) {
        std::vector<std::string> chain = step.chain;
        chain.push_back(step.file + ":" + std::to_string(inc.line));
        const int first_line = direct ? inc.line : step.first_line;
        auto report_break = [&](const std::string& shown, std::string why) {
          chain.push_back(shown);
          report.violations.push_back(
              {origin, first_line, chain, std::move(why)});
        };
        const std::string target = ProjectFile(inc.path);
        if (!target.empty()) {
          ++report.includes_followed;
          const std::string folder = FolderOf(table_, target);
          if (folder == rule->folder) continue;  // checked as its own origin
          const bool allowed =
              rule->any_folder
                  ? std::none_of(rule->forbidden_folders.begin(),
                                 rule->forbidden_folders.end(),
                                 [&](const std::string& f) {
                                   return InFolder(folder, f);
                                 })
                  : std::any_of(rule->folders.begin(), rule->folders.end(),
                                [&](const std::string& f) {
                                  return InFolder(folder, f);
                                });
          if (!allowed) {
            report_break(target,
                         rule->folder + "/ may not include " + folder + "/");
          } else if (seen.insert(target).second) {
            queue.push_back({target, chain, first_line});
          }
          continue;
        }
        if (!inc.angled) {
          // A file fact, told from the file itself only.
          if (direct) {
            report_break("\"" + inc.path + "\"",
                         "resolves to no file under the root");
          }
          continue;
        }
        if (IsStandardHeader(inc.path) || rule->any_library) continue;
        const std::string shown = "<" + inc.path + ">";
        const Library* lib = LibraryOf(table_, inc.path);
        if (lib == nullptr) {
          report_break(shown, "is in no library of the layer table");
        } else if (Contains(rule->libraries, lib->name)) {
          continue;
        } else if (Contains(rule->cc_only_libraries, lib->name)) {
          if (!(direct && origin_is_cc)) {
            report_break(shown, rule->folder + "/ may include " + lib->name +
                                    " only in its .cc files");
          }
        } else {
          report_break(shown, rule->folder + "/ may not include " + lib->name);
        }
      }
    }
  }

 private:
  const std::vector<Include>& Includes(const std::string& file) {
    auto it = includes_.find(file);
    if (it == includes_.end()) {
      it = includes_.emplace(file, ReadIncludes(root_ + "/" + file)).first;
    }
    return it->second;
  }

  // `path` relative to the root if it names a file under it, else "".
  std::string ProjectFile(const std::string& path) const {
    const std::string normal =
        fs::path(path).lexically_normal().generic_string();
    if (normal.empty() || StartsWith(normal, "..") || normal[0] == '/') {
      return "";
    }
    std::error_code ec;
    return fs::is_regular_file(fs::path(root_) / normal, ec) ? normal : "";
  }

  const std::string root_;
  const LayerTable& table_;
  std::map<std::string, std::vector<Include>> includes_;
};

}  // namespace

std::string Violation::Message() const {
  std::string out;
  for (const std::string& hop : chain) {
    if (!out.empty()) out += " -> ";
    out += hop;
  }
  return out + ": " + rule;
}

StatusOr<LayeringReport> CheckLayering(const std::string& root,
                                       const LayerTable& table) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    return NotFoundError(root + ": not a directory");
  }
  for (const LayerRule& rule : table.layers) {
    for (const auto* names : {&rule.libraries, &rule.cc_only_libraries}) {
      for (const std::string& name : *names) {
        const bool known =
            std::any_of(table.libraries.begin(), table.libraries.end(),
                        [&](const Library& lib) { return lib.name == name; });
        if (!known) {
          return InvalidArgumentError(rule.folder + "/: library '" + name +
                                      "' is not in the table");
        }
      }
    }
  }
  Checker checker(root, table);
  LayeringReport report;
  for (const LayerRule& rule : table.layers) {
    report.files_per_folder.emplace(rule.folder, 0);
  }
  for (const std::string& file : checker.Scan()) checker.Check(file, report);
  std::sort(report.violations.begin(), report.violations.end(),
            [](const Violation& a, const Violation& b) {
              return std::forward_as_tuple(a.file, a.line, a.chain, a.rule) <
                     std::forward_as_tuple(b.file, b.line, b.chain, b.rule);
            });
  return report;
}

}  // namespace engram::testing
