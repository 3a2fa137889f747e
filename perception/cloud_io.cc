#include "perception/cloud_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/lzf.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <vector>

#include "perception/ply_header.h"

namespace engram::perception {
namespace {

// PCL prints its own complaints to stderr; ours come back as a Status.
void QuietPcl() {
  static std::once_flag once;
  std::call_once(
      once, [] { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); });
}

std::string Lower(std::string s) {
  for (char& c : s) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return s;
}

std::string Extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return "";
  return Lower(path.substr(dot + 1));
}

// What we need to know of a PCD header to check it against the bytes before
// PCL trusts it.
struct PcdHeaderSummary {
  size_t header_bytes = 0;  // offset of the first data byte
  uint64_t points = 0;
  uint64_t point_step = 0;
  uint64_t values_per_point = 0;
  uint64_t width = 0, height = 1;
  std::string data;  // ascii, binary, binary_compressed
  // The field lines, checked: as many of each as of fields.
  std::vector<std::string> fields, types;
  std::vector<uint64_t> sizes, counts;
};

StatusOr<uint64_t> ParseCount(const std::string& token, const char* what) {
  if (token.empty() || token.size() > 12) {
    return InvalidArgumentError(std::string("PCD header: bad ") + what + " '" +
                                token + "'");
  }
  uint64_t value = 0;
  for (char c : token) {
    if (c < '0' || c > '9') {
      return InvalidArgumentError(std::string("PCD header: bad ") + what +
                                  " '" + token + "'");
    }
    value = value * 10 + static_cast<uint64_t>(c - '0');
  }
  return value;
}

StatusOr<PcdHeaderSummary> ScanPcdHeader(std::string_view bytes) {
  PcdHeaderSummary summary;
  std::vector<std::string> fields, sizes, types, counts;
  uint64_t width = 0, height = 0;
  bool have_points = false, have_width = false, have_height = false;
  size_t pos = 0;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string line(bytes.substr(pos, end - pos));
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string key;
    in >> key;
    std::vector<std::string> values;
    for (std::string v; in >> v;) values.push_back(v);
    if (key == "FIELDS") {
      fields = values;
    } else if (key == "SIZE") {
      sizes = values;
    } else if (key == "TYPE") {
      types = values;
    } else if (key == "COUNT") {
      counts = values;
    } else if (key == "WIDTH" && values.size() == 1) {
      ASSIGN_OR_RETURN(width, ParseCount(values[0], "WIDTH"));
      have_width = true;
    } else if (key == "HEIGHT" && values.size() == 1) {
      ASSIGN_OR_RETURN(height, ParseCount(values[0], "HEIGHT"));
      have_height = true;
    } else if (key == "POINTS" && values.size() == 1) {
      ASSIGN_OR_RETURN(summary.points, ParseCount(values[0], "POINTS"));
      have_points = true;
    } else if (key == "DATA") {
      if (values.size() != 1) {
        return InvalidArgumentError("PCD header: DATA needs one value");
      }
      summary.data = Lower(values[0]);
      summary.header_bytes = std::min(pos, bytes.size());
      break;
    } else if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    } else {
      return InvalidArgumentError("PCD header: unexpected line '" +
                                  line.substr(0, 40) + "'");
    }
  }
  if (summary.data.empty()) {
    return InvalidArgumentError("PCD header: no DATA line (not a PCD file?)");
  }
  if (summary.data != "ascii" && summary.data != "binary" &&
      summary.data != "binary_compressed") {
    return InvalidArgumentError("PCD header: unknown DATA '" + summary.data +
                                "'");
  }
  if (fields.empty()) return InvalidArgumentError("PCD header: no FIELDS");
  if (sizes.size() != fields.size() || types.size() != fields.size()) {
    return InvalidArgumentError(
        "PCD header: FIELDS, SIZE and TYPE differ in length");
  }
  if (!counts.empty() && counts.size() != fields.size()) {
    return InvalidArgumentError(
        "PCD header: COUNT and FIELDS differ in length");
  }
  for (size_t i = 0; i < fields.size(); ++i) {
    ASSIGN_OR_RETURN(uint64_t size, ParseCount(sizes[i], "SIZE"));
    uint64_t count = 1;
    if (!counts.empty()) {
      ASSIGN_OR_RETURN(count, ParseCount(counts[i], "COUNT"));
    }
    if (size != 1 && size != 2 && size != 4 && size != 8) {
      return InvalidArgumentError("PCD header: bad SIZE of field " + fields[i]);
    }
    if (types[i] != "F" && types[i] != "I" && types[i] != "U") {
      return InvalidArgumentError("PCD header: bad TYPE of field " + fields[i]);
    }
    if (count == 0 || count > 100000) {
      return InvalidArgumentError("PCD header: bad COUNT of field " +
                                  fields[i]);
    }
    summary.point_step += size * count;
    summary.values_per_point += count;
    summary.sizes.push_back(size);
    summary.counts.push_back(count);
  }
  summary.fields = fields;
  summary.types = types;
  if (!have_width) return InvalidArgumentError("PCD header: no WIDTH");
  if (!have_height) height = 1;
  if (!have_points) summary.points = width * height;
  if (width * height != summary.points) {
    return InvalidArgumentError(
        "PCD header: WIDTH * HEIGHT differs from POINTS");
  }
  summary.width = width;
  summary.height = height;
  return summary;
}

Status CheckBodyFits(const PcdHeaderSummary& h, std::string_view bytes) {
  const uint64_t body = bytes.size() - h.header_bytes;
  const uint64_t expected = h.points * h.point_step;
  if (h.data == "binary") {
    if (body < expected) {
      return InvalidArgumentError(
          "PCD truncated: header promises " + std::to_string(h.points) +
          " points (" + std::to_string(expected) + " bytes), body has " +
          std::to_string(body) + " bytes");
    }
  } else if (h.data == "binary_compressed") {
    if (body < 8) return InvalidArgumentError("PCD truncated: no sizes");
    uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, bytes.data() + h.header_bytes, 4);
    std::memcpy(&uncompressed, bytes.data() + h.header_bytes + 4, 4);
    if (uncompressed != expected) {
      return InvalidArgumentError(
          "PCD header promises " + std::to_string(h.points) + " points (" +
          std::to_string(expected) + " bytes) but the compressed body holds " +
          std::to_string(uncompressed) + " bytes");
    }
    // LZF's longest back-reference, 3 bytes, stands for 264: no body
    // decompresses to more than 88 times its size.
    if (uncompressed > uint64_t{compressed} * 88) {
      return InvalidArgumentError(
          "PCD: a compressed body of " + std::to_string(compressed) +
          " bytes cannot hold " + std::to_string(uncompressed) +
          " bytes (LZF expands at most 88 times)");
    }
    if (body - 8 < compressed) {
      return InvalidArgumentError("PCD truncated: compressed body needs " +
                                  std::to_string(compressed) + " bytes, has " +
                                  std::to_string(body - 8));
    }
  } else {
    // Each ascii value takes at least one character and one separator.
    if (h.points * h.values_per_point > body) {
      return InvalidArgumentError("PCD truncated: header promises " +
                                  std::to_string(h.points) +
                                  " points, the ascii body is too short");
    }
  }
  return OkStatus();
}

// Reads field `f`'s first element of point `i` as a double.
double ReadScalar(const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& f,
                  size_t i) {
  const uint8_t* p = cloud.data.data() + i * cloud.point_step + f.offset;
  switch (f.datatype) {
    case pcl::PCLPointField::INT8: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::UINT8: {
      uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::INT16: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::UINT16: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::INT32: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return 0.0;
  }
}

size_t FieldBytes(uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 4;
  }
}

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& cloud,
                                    const char* name) {
  for (const auto& f : cloud.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

// PCL's datatype of a PCD TYPE and SIZE; 0 when PCL has none.
uint8_t PclDatatype(const std::string& type, uint64_t size) {
  if (type == "F") {
    return size == 4   ? pcl::PCLPointField::FLOAT32
           : size == 8 ? pcl::PCLPointField::FLOAT64
                       : 0;
  }
  const bool is_signed = type == "I";
  switch (size) {
    case 1:
      return is_signed ? pcl::PCLPointField::INT8 : pcl::PCLPointField::UINT8;
    case 2:
      return is_signed ? pcl::PCLPointField::INT16 : pcl::PCLPointField::UINT16;
    case 4:
      return is_signed ? pcl::PCLPointField::INT32 : pcl::PCLPointField::UINT32;
    default:
      return 0;
  }
}

// The common layouts (binary or binary_compressed, one value per field, no
// padding fields) read straight from the bytes, without PCL's reader: it
// copies the whole file into a stream for the header and this is 10 times
// faster on a 640x480 scene (docs/performance.md). nullopt: not such a
// layout, PCL reads it. The header has passed ScanPcdHeader and
// CheckBodyFits.
StatusOr<std::optional<pcl::PCLPointCloud2>> ReadCommonBinaryPcd(
    const PcdHeaderSummary& h, std::string_view bytes) {
  if (h.data == "ascii") return std::optional<pcl::PCLPointCloud2>();
  pcl::PCLPointCloud2 blob;
  uint32_t offset = 0;
  for (size_t i = 0; i < h.fields.size(); ++i) {
    const uint8_t datatype = PclDatatype(h.types[i], h.sizes[i]);
    if (h.counts[i] != 1 || datatype == 0 || h.fields[i] == "_") {
      return std::optional<pcl::PCLPointCloud2>();
    }
    pcl::PCLPointField f;
    f.name = h.fields[i];
    f.offset = offset;
    f.datatype = datatype;
    f.count = 1;
    blob.fields.push_back(f);
    offset += static_cast<uint32_t>(h.sizes[i]);
  }
  blob.width = static_cast<uint32_t>(h.width);
  blob.height = static_cast<uint32_t>(h.height);
  blob.point_step = offset;
  blob.row_step = offset * blob.width;
  blob.is_dense = false;
  const size_t n = static_cast<size_t>(h.points);
  const size_t total = n * offset;
  const char* body = bytes.data() + h.header_bytes;
  if (h.data == "binary") {
    blob.data.assign(body, body + total);
    return std::optional<pcl::PCLPointCloud2>(std::move(blob));
  }
  // binary_compressed: sizes, then LZF of the fields one after the other
  // (all x, then all y, ...); CheckBodyFits has checked both sizes.
  uint32_t compressed = 0;
  std::memcpy(&compressed, body, 4);
  std::vector<uint8_t> columns(total);
  if (total > 0) {
    const unsigned int got = pcl::lzfDecompress(
        body + 8, compressed, columns.data(), static_cast<unsigned int>(total));
    if (got != total) {
      return InvalidArgumentError(
          "PCD: the compressed body does not decompress to " +
          std::to_string(total) + " bytes");
    }
  }
  blob.data.resize(total);
  size_t column = 0;
  for (const pcl::PCLPointField& f : blob.fields) {
    const size_t size = FieldBytes(f.datatype);
    const uint8_t* src = columns.data() + column;
    uint8_t* dst = blob.data.data() + f.offset;
    for (size_t i = 0; i < n; ++i) {
      std::memcpy(dst + i * offset, src + i * size, size);
    }
    column += n * size;
  }
  return std::optional<pcl::PCLPointCloud2>(std::move(blob));
}

StatusOr<CloudReadResult> FromPcl(const pcl::PCLPointCloud2& in,
                                  const CloudReadOptions& options) {
  const size_t n = static_cast<size_t>(in.width) * in.height;
  if (n > options.max_points) {
    return ResourceExhaustedError("cloud has " + std::to_string(n) +
                                  " points, the limit is " +
                                  std::to_string(options.max_points));
  }
  if (in.data.size() < n * in.point_step) {
    return InvalidArgumentError("cloud data shorter than its header");
  }
  const pcl::PCLPointField* fx = FindField(in, "x");
  const pcl::PCLPointField* fy = FindField(in, "y");
  const pcl::PCLPointField* fz = FindField(in, "z");
  if (fx == nullptr || fy == nullptr || fz == nullptr) {
    return InvalidArgumentError("cloud has no x, y and z fields");
  }
  for (const auto& f : in.fields) {
    if (static_cast<size_t>(f.offset) + FieldBytes(f.datatype) >
        in.point_step) {
      return InvalidArgumentError("field " + f.name +
                                  " lies outside the point");
    }
  }
  const pcl::PCLPointField* frgb = FindField(in, "rgb");
  if (frgb == nullptr) frgb = FindField(in, "rgba");
  if (frgb != nullptr && FieldBytes(frgb->datatype) != 4) frgb = nullptr;
  const pcl::PCLPointField* fr = FindField(in, "red");
  const pcl::PCLPointField* fg = FindField(in, "green");
  const pcl::PCLPointField* fb = FindField(in, "blue");
  const bool separate_rgb = frgb == nullptr && fr && fg && fb;
  const pcl::PCLPointField* flabel = FindField(in, "label");

  CloudReadResult result;
  PointCloud& cloud = result.cloud;
  cloud.points.reserve(n);
  if (frgb != nullptr || separate_rgb) cloud.colors.reserve(n);
  if (flabel != nullptr) cloud.labels.reserve(n);
  const bool float_xyz = fx->datatype == pcl::PCLPointField::FLOAT32 &&
                         fy->datatype == pcl::PCLPointField::FLOAT32 &&
                         fz->datatype == pcl::PCLPointField::FLOAT32;
  const bool uint_label =
      flabel != nullptr && flabel->datatype == pcl::PCLPointField::UINT32;
  for (size_t i = 0; i < n; ++i) {
    Point p;
    if (float_xyz) {
      // The common layout without the per-field type switch.
      const uint8_t* at = in.data.data() + i * in.point_step;
      float x, y, z;
      std::memcpy(&x, at + fx->offset, 4);
      std::memcpy(&y, at + fy->offset, 4);
      std::memcpy(&z, at + fz->offset, 4);
      p = Point(x, y, z);
    } else {
      p = Point(ReadScalar(in, *fx, i), ReadScalar(in, *fy, i),
                ReadScalar(in, *fz, i));
    }
    if (!IsFinite(p)) {
      ++result.non_finite;
      if (!options.keep_non_finite) continue;
    }
    cloud.points.push_back(p);
    if (frgb != nullptr) {
      uint32_t v;
      std::memcpy(&v, in.data.data() + i * in.point_step + frgb->offset, 4);
      cloud.colors.push_back({static_cast<uint8_t>((v >> 16) & 0xff),
                              static_cast<uint8_t>((v >> 8) & 0xff),
                              static_cast<uint8_t>(v & 0xff)});
    } else if (separate_rgb) {
      auto channel = [&](const pcl::PCLPointField* f) {
        const double v = ReadScalar(in, *f, i);
        return static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
      };
      cloud.colors.push_back({channel(fr), channel(fg), channel(fb)});
    }
    if (uint_label) {
      uint32_t v;
      std::memcpy(&v, in.data.data() + i * in.point_step + flabel->offset, 4);
      cloud.labels.push_back(v);
    } else if (flabel != nullptr) {
      const double v = ReadScalar(in, *flabel, i);
      cloud.labels.push_back(v < 0 ? 0u : static_cast<uint32_t>(v));
    }
  }
  if (options.keep_non_finite && in.height > 1) {
    cloud.width = in.width;
    cloud.height = in.height;
  } else {
    cloud.width = static_cast<uint32_t>(cloud.points.size());
    cloud.height = 1;
  }
  return result;
}

StatusOr<std::string> ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return NotFoundError("cannot open: " + std::string(std::strerror(errno)));
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return NotFoundError("read failed");
  return buffer.str();
}

bool LooksLikePcd(std::string_view bytes) {
  for (const char* key : {"FIELDS", "# .PCD", "VERSION"}) {
    if (bytes.substr(0, 256).find(key) != std::string_view::npos) return true;
  }
  return false;
}

StatusOr<CloudReadResult> ReadPly(const std::string& path,
                                  const CloudReadOptions& options) {
  QuietPcl();
  RETURN_IF_ERROR(CheckPlyFileHeader(path));
  pcl::PCLPointCloud2 blob;
  try {
    pcl::PLYReader reader;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int ply_version = 0, data_type = 0;
    unsigned int data_idx = 0;
    if (reader.readHeader(path, blob, origin, orientation, ply_version,
                          data_type, data_idx) < 0) {
      return InvalidArgumentError("malformed PLY header");
    }
    if (static_cast<uint64_t>(blob.width) * blob.height > options.max_points) {
      return ResourceExhaustedError(
          "PLY has " + std::to_string(uint64_t{blob.width} * blob.height) +
          " points, the limit is " + std::to_string(options.max_points));
    }
    if (reader.read(path, blob) < 0) {
      return InvalidArgumentError("malformed or truncated PLY file");
    }
  } catch (const std::exception& e) {
    return InvalidArgumentError(std::string("malformed PLY file: ") + e.what());
  }
  return FromPcl(blob, options);
}

}  // namespace

float PackRgb(const Rgb& color) {
  const uint32_t v = (uint32_t{color[0]} << 16) | (uint32_t{color[1]} << 8) |
                     uint32_t{color[2]};
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}

Rgb UnpackRgb(float packed) {
  uint32_t v;
  std::memcpy(&v, &packed, 4);
  return {static_cast<uint8_t>((v >> 16) & 0xff),
          static_cast<uint8_t>((v >> 8) & 0xff),
          static_cast<uint8_t>(v & 0xff)};
}

StatusOr<CloudReadResult> ParsePcd(std::string_view bytes,
                                   const CloudReadOptions& options) {
  QuietPcl();
  ASSIGN_OR_RETURN(PcdHeaderSummary header, ScanPcdHeader(bytes));
  if (header.points > options.max_points) {
    return ResourceExhaustedError("PCD has " + std::to_string(header.points) +
                                  " points, the limit is " +
                                  std::to_string(options.max_points));
  }
  if (header.point_step != 0 &&
      header.points > options.max_decoded_bytes / header.point_step) {
    return ResourceExhaustedError(
        "PCD declares " + std::to_string(header.points) + " points of " +
        std::to_string(header.point_step) + " bytes, more than the limit of " +
        std::to_string(options.max_decoded_bytes) + " bytes");
  }
  RETURN_IF_ERROR(CheckBodyFits(header, bytes));
  if (!options.use_pcl_reader) {
    ASSIGN_OR_RETURN(std::optional<pcl::PCLPointCloud2> common,
                     ReadCommonBinaryPcd(header, bytes));
    if (common) return FromPcl(*common, options);
  }
  pcl::PCLPointCloud2 blob;
  try {
    pcl::PCDReader reader;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int pcd_version = 0, data_type = 0;
    unsigned int data_idx = 0;
    // PCL reads the header only, and must read what ScanPcdHeader read:
    // its reader reads on past DATA while lines look like header lines, so
    // a body holding one would size the body read from a header never
    // checked against the bytes.
    std::istringstream head{std::string(bytes.substr(0, header.header_bytes))};
    if (reader.readHeader(head, blob, origin, orientation, pcd_version,
                          data_type, data_idx) < 0) {
      return InvalidArgumentError("malformed PCD header");
    }
    if (uint64_t{blob.width} * blob.height != header.points ||
        blob.point_step != header.point_step ||
        data_type != (header.data == "ascii"    ? 0
                      : header.data == "binary" ? 1
                                                : 2)) {
      return InvalidArgumentError(
          "PCD header: inconsistent, PCL reads another header");
    }
    if (data_type == 0) {
      std::istringstream stream{std::string(bytes)};
      stream.seekg(static_cast<std::streamoff>(header.header_bytes));
      if (reader.readBodyASCII(stream, blob, pcd_version) < 0) {
        return InvalidArgumentError("malformed or truncated ascii PCD body");
      }
    } else {
      if (reader.readBodyBinary(
              reinterpret_cast<const unsigned char*>(bytes.data()), blob,
              pcd_version, data_type == 2,
              static_cast<unsigned int>(header.header_bytes)) < 0) {
        return InvalidArgumentError("malformed binary PCD body");
      }
    }
  } catch (const std::exception& e) {
    return InvalidArgumentError(std::string("malformed PCD: ") + e.what());
  }
  return FromPcl(blob, options);
}

StatusOr<CloudReadResult> ParseWashingtonText(std::string_view text,
                                              const CloudReadOptions& options) {
  CloudReadResult result;
  PointCloud& cloud = result.cloud;
  bool colors = false;
  size_t pos = 0, line_number = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string line(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#')
      continue;
    double v[6];
    int n = 0;
    const char* s = line.c_str();
    while (n < 6) {
      char* next = nullptr;
      errno = 0;
      const double value = std::strtod(s, &next);
      if (next == s) break;
      v[n++] = value;
      s = next;
    }
    while (*s == ' ' || *s == '\t' || *s == '\r') ++s;
    if (n < 3 || *s != '\0') {
      return InvalidArgumentError("line " + std::to_string(line_number) +
                                  ": expected `x y z [rgb imX imY]`");
    }
    if (cloud.points.size() >= options.max_points) {
      return ResourceExhaustedError(
          "more than " + std::to_string(options.max_points) + " points");
    }
    if (cloud.points.empty()) colors = n >= 4;
    const Point p(static_cast<float>(v[0]), static_cast<float>(v[1]),
                  static_cast<float>(v[2]));
    if (!IsFinite(p)) {
      ++result.non_finite;
      if (!options.keep_non_finite) continue;
    }
    cloud.points.push_back(p);
    if (colors) {
      cloud.colors.push_back(n >= 4 ? UnpackRgb(static_cast<float>(v[3]))
                                    : Rgb{0, 0, 0});
    }
  }
  cloud.width = static_cast<uint32_t>(cloud.points.size());
  cloud.height = 1;
  return result;
}

StatusOr<CloudReadResult> ReadPointCloudFile(const std::string& path,
                                             const CloudReadOptions& options) {
  const std::string ext = Extension(path);
  if (ext == "ply") {
    std::ifstream probe(path);
    if (!probe) {
      return NotFoundError(path + ": cannot open: " + std::strerror(errno));
    }
    auto result = ReadPly(path, options);
    if (!result.ok()) return result.status().WithContext(path);
    return result;
  }
  auto bytes = ReadWholeFile(path);
  if (!bytes.ok()) return bytes.status().WithContext(path);
  StatusOr<CloudReadResult> result =
      (ext == "pcd" || (ext != "txt" && LooksLikePcd(*bytes)))
          ? ParsePcd(*bytes, options)
          : ParseWashingtonText(*bytes, options);
  if (!result.ok()) return result.status().WithContext(path);
  return result;
}

StatusOr<std::string> EncodePcd(const PointCloud& cloud, PcdEncoding encoding) {
  QuietPcl();
  if (cloud.has_colors() && cloud.colors.size() != cloud.size()) {
    return InvalidArgumentError("colours and points differ in number");
  }
  if (cloud.has_labels() && cloud.labels.size() != cloud.size()) {
    return InvalidArgumentError("labels and points differ in number");
  }
  pcl::PCLPointCloud2 blob;
  uint32_t offset = 0;
  auto add_field = [&](const char* name, uint8_t type) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    blob.fields.push_back(f);
    offset += 4;
  };
  add_field("x", pcl::PCLPointField::FLOAT32);
  add_field("y", pcl::PCLPointField::FLOAT32);
  add_field("z", pcl::PCLPointField::FLOAT32);
  // Packed colour: a float in the binary encodings (PCL's PointXYZRGB); in
  // ascii an unsigned integer, because most packed colours are denormal
  // floats that text parsers flush to zero.
  if (cloud.has_colors()) {
    add_field("rgb", encoding == PcdEncoding::kAscii
                         ? pcl::PCLPointField::UINT32
                         : pcl::PCLPointField::FLOAT32);
  }
  if (cloud.has_labels()) add_field("label", pcl::PCLPointField::UINT32);
  blob.point_step = offset;
  if (cloud.is_organized()) {
    blob.width = cloud.width;
    blob.height = cloud.height;
  } else {
    blob.width = static_cast<uint32_t>(cloud.size());
    blob.height = 1;
  }
  blob.row_step = blob.point_step * blob.width;
  blob.is_dense = false;
  blob.data.resize(cloud.size() * blob.point_step);
  for (size_t i = 0; i < cloud.size(); ++i) {
    uint8_t* p = blob.data.data() + i * blob.point_step;
    const Eigen::Vector3f q = cloud.points[i].cast<float>();
    std::memcpy(p, q.data(), 12);
    size_t at = 12;
    if (cloud.has_colors()) {
      const float rgb = PackRgb(cloud.colors[i]);
      std::memcpy(p + at, &rgb, 4);
      at += 4;
    }
    if (cloud.has_labels()) std::memcpy(p + at, &cloud.labels[i], 4);
  }
  const Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  const Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  pcl::PCDWriter writer;
  std::ostringstream out;
  try {
    switch (encoding) {
      case PcdEncoding::kAscii: {
        out << writer.generateHeaderASCII(blob, origin, orientation)
            << "DATA ascii\n";
        char buf[64];
        for (size_t i = 0; i < cloud.size(); ++i) {
          const auto& q = cloud.points[i];
          std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g",
                        static_cast<double>(static_cast<float>(q.x())),
                        static_cast<double>(static_cast<float>(q.y())),
                        static_cast<double>(static_cast<float>(q.z())));
          out << buf;
          if (cloud.has_colors()) {
            const Rgb& c = cloud.colors[i];
            out << ' '
                << ((uint32_t{c[0]} << 16) | (uint32_t{c[1]} << 8) | c[2]);
          }
          if (cloud.has_labels()) out << ' ' << cloud.labels[i];
          out << '\n';
        }
        break;
      }
      case PcdEncoding::kBinary:
        out << writer.generateHeaderBinary(blob, origin, orientation)
            << "DATA binary\n";
        out.write(reinterpret_cast<const char*>(blob.data.data()),
                  static_cast<std::streamsize>(blob.data.size()));
        break;
      case PcdEncoding::kBinaryCompressed:
        if (writer.writeBinaryCompressed(out, blob, origin, orientation) < 0) {
          return InternalError("PCL could not compress the cloud");
        }
        break;
    }
  } catch (const std::exception& e) {
    return InternalError(std::string("PCD encoding failed: ") + e.what());
  }
  return out.str();
}

Status WritePcdFile(const std::string& path, const PointCloud& cloud,
                    PcdEncoding encoding) {
  ASSIGN_OR_RETURN(std::string bytes, EncodePcd(cloud, encoding));
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      return NotFoundError(path + ": cannot write: " + std::strerror(errno));
    }
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) return InternalError(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return InternalError(path + ": rename failed: " + std::strerror(errno));
  }
  return OkStatus();
}

}  // namespace engram::perception
