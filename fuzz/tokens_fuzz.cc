// libFuzzer target: the tokens file (server::ParseTokensFile, what
// TokenRegistry::AddFromFile reads at every start).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "server/auth.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)engram::server::ParseTokensFile(
      std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
