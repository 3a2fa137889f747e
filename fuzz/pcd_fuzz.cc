// libFuzzer target: a PCD file (ascii, binary, binary_compressed) as the
// server reads one from a request's "pcd" cloud or a scene
// (server::ParseWirePcd, the server's default limits). Nothing is checked
// beyond: no crash, no sanitizer report, no allocation beyond the limits.
#include <cstddef>
#include <cstdint>
#include <string>

#include "api/cloud.h"
#include "server/cloud_decode.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  (void)engram::server::ParseWirePcd(bytes, "/cloud",
                                     engram::api::CloudLimits{});
  return 0;
}
