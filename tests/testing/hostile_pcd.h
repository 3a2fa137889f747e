// A binary_compressed PCD whose header declares far more than its body
// holds: `fields` float fields (x, y, z, then f3, f4, ...) for `points`
// points, the uncompressed size that declaration implies, and `body_bytes`
// of filler as the compressed data. What a client sends to make a decoder
// allocate the declared size: a few kilobytes that ask for gigabytes.
#ifndef ENGRAM_TESTS_TESTING_HOSTILE_PCD_H_
#define ENGRAM_TESTS_TESTING_HOSTILE_PCD_H_

#include <cstdint>
#include <cstring>
#include <string>

namespace engram::testing {

inline std::string CompressedPcdDeclaring(int fields, uint64_t points,
                                          uint32_t body_bytes) {
  std::string names = "x y z", sizes = "4 4 4", types = "F F F",
              counts = "1 1 1";
  for (int i = 3; i < fields; ++i) {
    names += " f" + std::to_string(i);
    sizes += " 4";
    types += " F";
    counts += " 1";
  }
  std::string pcd = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  pcd += "FIELDS " + names + "\nSIZE " + sizes + "\nTYPE " + types +
         "\nCOUNT " + counts + "\nWIDTH " + std::to_string(points) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(points) + "\nDATA binary_compressed\n";
  const uint64_t declared = points * 4 * static_cast<uint64_t>(fields);
  const uint32_t uncompressed =
      declared > UINT32_MAX ? UINT32_MAX : static_cast<uint32_t>(declared);
  char sizes_bytes[8];
  std::memcpy(sizes_bytes, &body_bytes, 4);
  std::memcpy(sizes_bytes + 4, &uncompressed, 4);
  pcd.append(sizes_bytes, 8);
  pcd.append(body_bytes, '\x20');
  return pcd;
}

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_TESTING_HOSTILE_PCD_H_
