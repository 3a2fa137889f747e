// libFuzzer target: the Washington RGB-D Object Dataset's text layout
// (perception::ParseWashingtonText), as `engram describe`, `engram eval` and
// the remote commands read a .txt view.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "perception/cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)engram::perception::ParseWashingtonText(text);
  engram::perception::CloudReadOptions keep;
  keep.keep_non_finite = true;
  (void)engram::perception::ParseWashingtonText(text, keep);
  return 0;
}
