// The client links engram_api and cpp-httplib only: no file of api/ or
// clients/cpp/ includes perception, models, storage, server, Eigen or PCL
// (so a robot builds the client without the perception stack).
#include <dirent.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace engram::testing {
namespace {

std::vector<std::string> Sources(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return out;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() > 2 && (name.substr(name.size() - 2) == ".h" ||
                            name.substr(name.size() - 3) == ".cc")) {
      out.push_back(dir + "/" + name);
    }
  }
  closedir(d);
  return out;
}

TEST(LayeringTest, ApiAndClientIncludeNothingAboveThem) {
  const std::string root = ENGRAM_SOURCE_DIR;
  const std::vector<std::string> forbidden = {
      "\"perception/", "\"models/", "\"storage/", "\"server/",
      "<Eigen",        "<pcl/",     "sqlite3.h"};
  size_t checked = 0;
  for (const std::string& dir : {root + "/api", root + "/clients/cpp"}) {
    for (const std::string& file : Sources(dir)) {
      std::ifstream in(file);
      std::string line;
      int number = 0;
      while (std::getline(in, line)) {
        ++number;
        if (line.rfind("#include", 0) != 0) continue;
        for (const std::string& f : forbidden) {
          EXPECT_EQ(line.find(f), std::string::npos)
              << file << ":" << number << ": " << line;
        }
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 12u);
}

}  // namespace
}  // namespace engram::testing
