// libFuzzer target: a PLY file read by perception::ReadPointCloudFile (PCL's
// reader, then engram's field extraction), as `engram describe` and the
// remote commands read one. PCL reads PLY from a path only, so each input
// is written to one file in TMPDIR first.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "common/cloud_limits.h"
#include "perception/cloud_io.h"

namespace {

const std::string& InputPath() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") +
           "/engram_ply_fuzz_" + std::to_string(getpid()) + ".ply";
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  {
    std::ofstream out(InputPath(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data),
              static_cast<std::streamsize>(size));
    if (!out) return 0;
  }
  engram::perception::CloudReadOptions options;
  // The server's point limit; a PLY body is never larger than its file.
  options.max_points = engram::CloudLimits{}.max_points;
  (void)engram::perception::ReadPointCloudFile(InputPath(), options);
  return 0;
}
