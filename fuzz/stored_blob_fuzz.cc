// libFuzzer target: the blobs the knowledge base stores (storage/cloud_blob.h):
// a raw view's cloud blob, its point count, and a descriptor's float blob,
// as storage::SqliteStore decodes them from a database file that may be
// corrupt.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "storage/cloud_blob.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view blob(reinterpret_cast<const char*>(data), size);
  (void)engram::storage::CloudBlobPointCount(blob);
  (void)engram::storage::DecodeCloudBlob(blob);
  (void)engram::storage::DecodeFloatBlob(blob);
  return 0;
}
