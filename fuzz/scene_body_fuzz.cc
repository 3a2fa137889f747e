// libFuzzer target: the JSON body of POST /v1/robots/{robot}/scenes, decoded
// as the server decodes it (server::wire::DecodeSceneBody: the scene
// request's own JSON reader, then the cloud, a PCD with the server's reader,
// then the sensor pose) with the server's default api::CloudLimits.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "api/cloud.h"
#include "server/wire_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)engram::server::wire::DecodeSceneBody(
      std::string_view(reinterpret_cast<const char*>(data), size),
      engram::api::CloudLimits{});
  return 0;
}
