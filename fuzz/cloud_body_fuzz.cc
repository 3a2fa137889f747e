// libFuzzer target: the JSON body of the cloud-carrying knowledge requests
// (recognize, teach a view, an affordance, a grasp, plan a grasp), decoded
// as the server decodes it (server/wire.h: api::ParseJson, the request's
// parser, then the cloud with the server's default api::CloudLimits). Each
// input is decoded as each of the five bodies.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "api/cloud.h"
#include "server/http_request.h"
#include "server/wire.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace wire = engram::server::wire;
  engram::server::HttpRequest request;
  request.method = "POST";
  request.params = {"mug"};
  request.content_type = engram::server::kJsonContentType;
  request.body = std::string_view(reinterpret_cast<const char*>(data), size);
  const engram::api::CloudLimits limits;
  (void)wire::DecodeRecognize(request, limits);
  (void)wire::DecodeTeachView(request, limits);
  (void)wire::DecodeTeachAffordance(request, limits);
  (void)wire::DecodeTeachGrasp(request, limits);
  (void)wire::DecodePlanGrasp(request, limits);
  return 0;
}
