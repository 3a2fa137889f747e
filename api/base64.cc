#include "api/base64.h"

#include <array>
#include <cstdint>

namespace engram::api {
namespace {

constexpr char kAlphabet[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

constexpr std::array<int8_t, 256> MakeTable() {
  std::array<int8_t, 256> t{};
  for (auto& v : t) v = -1;
  for (int i = 0; i < 64; ++i) {
    t[static_cast<unsigned char>(kAlphabet[i])] = static_cast<int8_t>(i);
  }
  return t;
}
constexpr std::array<int8_t, 256> kTable = MakeTable();

}  // namespace

std::string Base64Encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const uint32_t v =
        static_cast<uint32_t>(static_cast<unsigned char>(bytes[i])) << 16 |
        static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8 |
        static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 2]));
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(kAlphabet[(v >> 6) & 63]);
    out.push_back(kAlphabet[v & 63]);
  }
  const size_t rest = bytes.size() - i;
  if (rest > 0) {
    uint32_t v = static_cast<uint32_t>(static_cast<unsigned char>(bytes[i]))
                 << 16;
    if (rest == 2) {
      v |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    }
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

StatusOr<std::string> Base64Decode(std::string_view text) {
  if (text.size() % 4 != 0) {
    return InvalidArgumentError("base64 length " + std::to_string(text.size()) +
                                " is not a multiple of 4 (truncated?)");
  }
  if (text.empty()) return std::string();
  // Padding only in the last quantum: at most two '=' at its end.
  const size_t quanta = text.size() / 4;
  const char* last = text.data() + text.size() - 4;
  int pad = 0;
  if (last[3] == '=') {
    pad = last[2] == '=' ? 2 : 1;
  } else if (last[2] == '=') {
    // "xy=z": a character after the padding.
    return InvalidArgumentError("base64: invalid character at offset " +
                                std::to_string(text.size() - 1));
  }
  std::string out(quanta * 3 - static_cast<size_t>(pad), '\0');
  char* o = out.data();
  const auto* in = reinterpret_cast<const unsigned char*>(text.data());
  // Every quantum but the last: four alphabet characters to three bytes.
  // The table maps a character outside the alphabet to -1, so one OR of the
  // four looked-up values tells whether any was bad.
  for (size_t q = 0; q + 1 < quanta; ++q, in += 4, o += 3) {
    const int a = kTable[in[0]], b = kTable[in[1]], c = kTable[in[2]],
              d = kTable[in[3]];
    if ((a | b | c | d) < 0) {
      for (size_t k = 0; k < 4; ++k) {
        if (kTable[in[k]] < 0) {
          return InvalidArgumentError("base64: invalid character at offset " +
                                      std::to_string(4 * q + k));
        }
      }
    }
    const uint32_t v = static_cast<uint32_t>(a) << 18 |
                       static_cast<uint32_t>(b) << 12 |
                       static_cast<uint32_t>(c) << 6 | static_cast<uint32_t>(d);
    o[0] = static_cast<char>((v >> 16) & 0xff);
    o[1] = static_cast<char>((v >> 8) & 0xff);
    o[2] = static_cast<char>(v & 0xff);
  }
  // The last quantum, with its padding.
  const size_t base = text.size() - 4;
  uint32_t v = 0;
  for (size_t k = 0; k < 4; ++k) {
    if (k >= 4 - static_cast<size_t>(pad)) {
      v <<= 6;
      continue;
    }
    const int8_t d = kTable[in[k]];
    if (d < 0) {
      return InvalidArgumentError("base64: invalid character at offset " +
                                  std::to_string(base + k));
    }
    v = (v << 6) | static_cast<uint32_t>(d);
  }
  o[0] = static_cast<char>((v >> 16) & 0xff);
  if (pad < 2) o[1] = static_cast<char>((v >> 8) & 0xff);
  if (pad < 1) o[2] = static_cast<char>(v & 0xff);
  return out;
}

}  // namespace engram::api
