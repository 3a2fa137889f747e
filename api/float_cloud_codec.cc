#include "api/float_cloud_codec.h"

#include "api/json_fields.h"

namespace engram::api {

StatusOr<size_t> FloatCloudPointCount(size_t byte_count,
                                      FloatCloudLayout layout,
                                      const std::string& pointer) {
  const size_t stride = FloatPointBytes(layout);
  if (byte_count % stride != 0) {
    return FieldError(pointer, std::to_string(byte_count) +
                                   " bytes is not a whole number of " +
                                   std::to_string(stride) + "-byte points");
  }
  return byte_count / stride;
}

void AppendFloatPoint(std::string& bytes, FloatCloudLayout layout,
                      const std::array<float, 3>& xyz,
                      const std::array<float, 3>& rgb) {
  const size_t at = bytes.size();
  bytes.resize(at + FloatPointBytes(layout));
  char* p = bytes.data() + at;
  for (size_t k = 0; k < 3; ++k) StoreFloat32Le(xyz[k], p + 4 * k);
  if (layout == FloatCloudLayout::kXyzRgb) {
    for (size_t k = 0; k < 3; ++k) StoreFloat32Le(rgb[k], p + 12 + 4 * k);
  }
}

}  // namespace engram::api
