// libFuzzer target: base64 (api::Base64Decode), the encoding of every binary
// cloud a request carries.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "api/base64.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)engram::api::Base64Decode(
      std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
