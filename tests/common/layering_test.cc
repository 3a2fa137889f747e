// The layering of the tree: each folder includes only the folders below it
// and the libraries it owns, checked over every .h/.cc file of the checkout
// by following #include lines transitively (tests/testing/layering.h), so a
// header of an allowed folder that includes something forbidden counts as a
// break of the includer too. Bottom up:
//
//   common/       the standard headers only
//   perception/   common; Eigen; PCL only in .cc files
//   models/       common, perception; Eigen
//   storage/      common, models, perception, migrations; Eigen; SQLite,
//                 libpq, nlohmann-json and zlib only in .cc files
//   migrations/   nothing
//   api/          common; nlohmann-json (no Eigen, no PCL)
//   server/       common, perception, models, storage, migrations, api;
//                 Eigen, nlohmann-json; cpp-httplib and Nettle only in .cc
//   clients/cpp/  api, common; nlohmann-json; cpp-httplib only in .cc
//   tools/        anything but tests/
//   fuzz/         anything but tests/ (the libFuzzer targets)
//   tests/, bench/  anything
//
// How the table reads where the tree asked:
//  - "The standard headers" are those of the toolchain and the OS: C++ and C
//    standard headers, POSIX and Linux headers (<unistd.h>, <sys/stat.h>),
//    compiler intrinsics (<immintrin.h> in models/). Every folder may use
//    them, migrations/ too ("nothing" means no project folder and no
//    library).
//  - storage/ may use Eigen anywhere: its records carry poses
//    (storage/knowledge_store.h) and the perception headers it stores
//    (perception/point_cloud.h) are Eigen types.
//  - storage/ keeps its own libraries private: nlohmann-json (the audit
//    details, storage/store_common.cc) and zlib (storage/cloud_blob.cc) only
//    in .cc files, like SQLite and libpq.
//  - server/ may use what the folders below it show in their headers (Eigen
//    from perception/ and models/, nlohmann-json from api/ and its own
//    server/log.h), not what they keep in .cc files (PCL, SQLite, libpq,
//    zlib): those stay behind perception/ and storage/. Nettle (the token
//    hash, server/auth.cc) only in .cc files, like cpp-httplib.
//  - clients/cpp/ may use nlohmann-json anywhere: the api/ headers it builds
//    on (api/json_fields.h, api/messages.h) carry it.
//  - A file in no folder of the table, an angled include of a library the
//    table does not name (in a folder that is not tools/, tests/ or bench/),
//    and a quoted include that names no file are breaks too, so a new folder
//    or dependency is placed in the table before it is used.
// Build directories (build*) and node_modules/ are not part of the tree.
#include "tests/testing/layering.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/testing/paths.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"

namespace engram::testing {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;

// A rule that names what its folder may include.
LayerRule Restricted(std::string folder, std::vector<std::string> folders,
                     std::vector<std::string> libraries,
                     std::vector<std::string> cc_only_libraries) {
  LayerRule rule;
  rule.folder = std::move(folder);
  rule.folders = std::move(folders);
  rule.libraries = std::move(libraries);
  rule.cc_only_libraries = std::move(cc_only_libraries);
  return rule;
}

// A rule that lets its folder include any library and any folder but
// `forbidden_folders`.
LayerRule Anything(std::string folder,
                   std::vector<std::string> forbidden_folders) {
  LayerRule rule;
  rule.folder = std::move(folder);
  rule.any_folder = true;
  rule.forbidden_folders = std::move(forbidden_folders);
  rule.any_library = true;
  return rule;
}

LayerTable EngramLayers() {
  LayerTable table;
  table.libraries = {
      {"Eigen", {"Eigen/"}},
      {"PCL", {"pcl/"}},
      {"SQLite", {"sqlite3.h"}},
      // PostgreSQL's client library.
      {"libpq", {"libpq-fe.h"}},
      {"cpp-httplib", {"httplib.h"}},
      {"nlohmann-json", {"nlohmann/"}},
      {"zlib", {"zlib.h"}},
      {"Nettle", {"nettle/"}},
  };
  table.layers = {
      Restricted("common", {}, {}, {}),
      Restricted("perception", {"common"}, {"Eigen"}, {"PCL"}),
      Restricted("models", {"common", "perception"}, {"Eigen"}, {}),
      Restricted("storage", {"common", "models", "perception", "migrations"},
                 {"Eigen"}, {"SQLite", "libpq", "nlohmann-json", "zlib"}),
      Restricted("migrations", {}, {}, {}),
      Restricted("api", {"common"}, {"nlohmann-json"}, {}),
      Restricted(
          "server",
          {"common", "perception", "models", "storage", "migrations", "api"},
          {"Eigen", "nlohmann-json"}, {"cpp-httplib", "Nettle"}),
      Restricted("clients/cpp", {"api", "common"}, {"nlohmann-json"},
                 {"cpp-httplib"}),
      Anything("tools", {"tests"}),
      Anything("fuzz", {"tests"}),
      Anything("tests", {}),
      Anything("bench", {}),
  };
  table.skipped_top_level_prefixes = {"build"};
  table.skipped_dir_names = {"node_modules"};
  return table;
}

std::vector<std::string> Messages(const LayeringReport& report) {
  std::vector<std::string> out;
  for (const Violation& v : report.violations) out.push_back(v.Message());
  return out;
}

// A tree of files under a temporary root; each file is its lines.
class GeneratedTree {
 public:
  void Write(const std::string& path, const std::vector<std::string>& lines) {
    const std::filesystem::path file =
        std::filesystem::path(dir_.path()) / path;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream out(file);
    for (const std::string& line : lines) out << line << "\n";
  }
  const std::string& root() const { return dir_.path(); }

 private:
  TempDir dir_{"engram_layering"};
};

TEST(LayeringTest, TheTreeKeepsItsLayers) {
  const StatusOr<LayeringReport> report =
      CheckLayering(::engram::testing::SourceDir(), EngramLayers());
  ASSERT_OK(report);
  EXPECT_THAT(Messages(*report), IsEmpty());
  // Enough files per folder that the check cannot pass on an empty scan.
  const std::vector<std::pair<std::string, int>> at_least = {
      {"common", 5},     {"perception", 20}, {"models", 6},  {"storage", 5},
      {"migrations", 1}, {"api", 10},        {"server", 15}, {"clients/cpp", 5},
      {"tools", 40},     {"tests", 50},      {"bench", 5}};
  for (const auto& [folder, n] : at_least) {
    EXPECT_GE(report->files_per_folder.at(folder), n) << folder;
  }
  // The C++ client's files: api/ and clients/cpp/ together.
  EXPECT_GE(report->files_per_folder.at("api") +
                report->files_per_folder.at("clients/cpp"),
            12);
  EXPECT_GE(report->includes_followed, 500);
}

TEST(LayeringTest, FindsEachBreakOfAGeneratedTreeWithItsChain) {
  GeneratedTree tree;
  tree.Write("common/a.h", {"#include \"perception/b.h\""});
  tree.Write("perception/b.h", {"#include <vector>"});
  tree.Write("api/c.h", {"#include \"common/d.h\""});
  tree.Write("common/d.h", {"// Fine but for Eigen.", "#include <vector>",
                            "#include <Eigen/Core>"});
  tree.Write("perception/e.h", {"#include <pcl/point_types.h>"});
  tree.Write("perception/f.cc",
             {"#include \"perception/b.h\"", "", "#include <pcl/point_types.h>",
              "#include <Eigen/Core>"});
  const StatusOr<LayeringReport> report =
      CheckLayering(tree.root(), EngramLayers());
  ASSERT_OK(report);
  ASSERT_THAT(
      Messages(*report),
      ElementsAre(
          "api/c.h:1 -> common/d.h:3 -> <Eigen/Core>: api/ may not include "
          "Eigen",
          "common/a.h:1 -> perception/b.h: common/ may not include "
          "perception/",
          "common/d.h:3 -> <Eigen/Core>: common/ may not include Eigen",
          "perception/e.h:1 -> <pcl/point_types.h>: perception/ may include "
          "PCL only in its .cc files"));
  EXPECT_EQ(report->violations[0].file, "api/c.h");
  EXPECT_EQ(report->violations[0].line, 1);
  EXPECT_EQ(report->files_per_folder.at("common"), 2);
  EXPECT_EQ(report->files_per_folder.at("perception"), 3);
}

TEST(LayeringTest, ALibraryOfCcFilesReachedThroughAHeaderIsABreak) {
  GeneratedTree tree;
  tree.Write("common/h.h", {"#include <pcl/point_types.h>"});
  tree.Write("perception/g.cc", {"#include \"common/h.h\""});
  tree.Write("perception/p.h", {"#include <Eigen/Core>"});
  tree.Write("perception/p.cc", {"#include <pcl/point_types.h>"});
  // models/ may include perception/p.h (Eigen is fine); PCL in p.cc does not
  // leak.
  tree.Write("models/m.cc", {"#include \"perception/p.h\""});
  tree.Write("storage/s.h", {"#include <sqlite3.h>"});
  tree.Write("storage/s.cc", {"#include \"storage/s.h\"", "#include <zlib.h>"});
  tree.Write("server/v.cc", {"#include \"storage/s.h\""});
  const StatusOr<LayeringReport> report =
      CheckLayering(tree.root(), EngramLayers());
  ASSERT_OK(report);
  EXPECT_THAT(
      Messages(*report),
      ElementsAre(
          "common/h.h:1 -> <pcl/point_types.h>: common/ may not include PCL",
          "perception/g.cc:1 -> common/h.h:1 -> <pcl/point_types.h>: "
          "perception/ may include PCL only in its .cc files",
          "server/v.cc:1 -> storage/s.h:1 -> <sqlite3.h>: server/ may not "
          "include SQLite",
          "storage/s.h:1 -> <sqlite3.h>: storage/ may include SQLite only in "
          "its .cc files"));
}

// The C++ client builds without the perception stack: nothing of
// perception/, models/, storage/, server/, Eigen, PCL or SQLite in api/ or
// clients/cpp/, in a header or a .cc file.
TEST(LayeringTest, ApiAndClientMayIncludeNothingOfThePerceptionStack) {
  GeneratedTree tree;
  for (const char* file :
       {"perception/x.h", "models/x.h", "storage/x.h", "server/x.h"}) {
    tree.Write(file, {"#include <string>"});
  }
  const std::vector<std::string> includes = {
      "#include \"perception/x.h\"", "#include \"models/x.h\"",
      "#include \"storage/x.h\"",    "#include \"server/x.h\"",
      "#include <Eigen/Core>",       "#include <pcl/point_types.h>",
      "#include <sqlite3.h>"};
  tree.Write("api/x.cc", includes);
  tree.Write("clients/cpp/x.h", includes);
  const StatusOr<LayeringReport> report =
      CheckLayering(tree.root(), EngramLayers());
  ASSERT_OK(report);
  std::vector<std::string> expected;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"api/x.cc", "api"}, {"clients/cpp/x.h", "clients/cpp"}};
  for (const auto& [file, folder] : files) {
    const std::string no = ": " + folder + "/ may not include ";
    expected.push_back(file + ":1 -> perception/x.h" + no + "perception/");
    expected.push_back(file + ":2 -> models/x.h" + no + "models/");
    expected.push_back(file + ":3 -> storage/x.h" + no + "storage/");
    expected.push_back(file + ":4 -> server/x.h" + no + "server/");
    expected.push_back(file + ":5 -> <Eigen/Core>" + no + "Eigen");
    expected.push_back(file + ":6 -> <pcl/point_types.h>" + no + "PCL");
    expected.push_back(file + ":7 -> <sqlite3.h>" + no + "SQLite");
  }
  EXPECT_EQ(Messages(*report), expected);
}

TEST(LayeringTest, StrayFilesUnknownLibrariesAndDanglingIncludesAreBreaks) {
  GeneratedTree tree;
  tree.Write("docs/snippet.cc", {"#include <string>"});
  tree.Write("api/y.cc", {"#include <zmq.h>", "#include \"api/missing.h\"",
                          "#include <sys/stat.h>", "#include <immintrin.h>"});
  tree.Write("tests/t.h", {"#include <zmq.h>"});
  tree.Write("tools/u.cc", {"#include \"tests/t.h\"", "#include <zmq.h>"});
  tree.Write("build-x/generated.cc", {"#include <zmq.h>"});
  tree.Write("web/node_modules/addon/addon.cc", {"#include <zmq.h>"});
  const StatusOr<LayeringReport> report =
      CheckLayering(tree.root(), EngramLayers());
  ASSERT_OK(report);
  EXPECT_THAT(
      Messages(*report),
      ElementsAre(
          "api/y.cc:1 -> <zmq.h>: is in no library of the layer table",
          "api/y.cc:2 -> \"api/missing.h\": resolves to no file under the "
          "root",
          "docs/snippet.cc: is in no folder of the layer table",
          "tools/u.cc:1 -> tests/t.h: tools/ may not include tests/"));
}

TEST(LayeringTest, AMissingRootOrAnUnknownLibraryIsAnError) {
  EXPECT_THAT(CheckLayering("/nonexistent/engram", EngramLayers()),
              StatusIs(StatusCode::kNotFound));
  LayerTable table = EngramLayers();
  table.layers[0].libraries = {"Boost"};
  EXPECT_THAT(CheckLayering(::engram::testing::SourceDir(), table),
              StatusIs(StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace engram::testing
