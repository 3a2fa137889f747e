#include "perception/colour_histogram.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace engram::perception {
namespace {

double Linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

double LabF(double t) {
  constexpr double kDelta = 6.0 / 29.0;
  return t > kDelta * kDelta * kDelta ? std::cbrt(t)
                                      : t / (3 * kDelta * kDelta) + 4.0 / 29.0;
}

int Bin(double value, int bins) {
  return std::clamp(static_cast<int>(value * bins), 0, bins - 1);
}

}  // namespace

std::string_view ColourSpaceName(ColourSpace space) {
  switch (space) {
    case ColourSpace::kRgb:
      return "rgb";
    case ColourSpace::kHsv:
      return "hsv";
    case ColourSpace::kLab:
      return "lab";
    case ColourSpace::kYCbCr:
      return "ycbcr";
  }
  return "unknown";
}

StatusOr<ColourParams> ParseColourParams(std::string_view text) {
  const std::string t(text);
  const size_t colon = t.find(':');
  const std::string space = t.substr(0, colon);
  ColourParams p;
  bool found = false;
  for (ColourSpace s : {ColourSpace::kRgb, ColourSpace::kHsv, ColourSpace::kLab,
                        ColourSpace::kYCbCr}) {
    if (space == ColourSpaceName(s)) {
      p.space = s;
      found = true;
    }
  }
  if (!found) {
    return InvalidArgumentError(
        "colour space must be rgb, hsv, lab or ycbcr, "
        "not '" +
        space + "'");
  }
  if (colon == std::string::npos) return p;
  std::string rest = t.substr(colon + 1);
  const size_t second = rest.find(':');
  if (second != std::string::npos) {
    if (rest.substr(second + 1) != "joint") {
      return InvalidArgumentError("colour: '" + t +
                                  "' must be SPACE:BINS or SPACE:BINS:joint");
    }
    p.joint = true;
    rest = rest.substr(0, second);
  }
  char* end = nullptr;
  const long bins = std::strtol(rest.c_str(), &end, 10);
  if (rest.empty() || *end != '\0' || bins < 2 || bins > (p.joint ? 12 : 32)) {
    return InvalidArgumentError("colour: bins must be an integer in 2.." +
                                std::to_string(p.joint ? 12 : 32) + ", not '" +
                                rest + "'");
  }
  p.bins = static_cast<int>(bins);
  return p;
}

std::string ColourParamsName(const ColourParams& p) {
  return std::string(ColourSpaceName(p.space)) + ":" + std::to_string(p.bins) +
         (p.joint ? ":joint" : "");
}

size_t ColourHistogramLength(const ColourParams& p) {
  const size_t b = static_cast<size_t>(p.bins);
  return p.joint ? b * b * b : 3 * b;
}

std::array<double, 3> ConvertColour(const Rgb& rgb, ColourSpace space) {
  const double r = rgb[0] / 255.0, g = rgb[1] / 255.0, b = rgb[2] / 255.0;
  switch (space) {
    case ColourSpace::kRgb:
      return {r, g, b};
    case ColourSpace::kHsv: {
      const double max = std::max({r, g, b});
      const double min = std::min({r, g, b});
      const double c = max - min;
      double h = 0.0;
      if (c > 0.0) {
        if (max == r) {
          h = std::fmod((g - b) / c + 6.0, 6.0);
        } else if (max == g) {
          h = (b - r) / c + 2.0;
        } else {
          h = (r - g) / c + 4.0;
        }
      }
      return {h / 6.0, max > 0.0 ? c / max : 0.0, max};
    }
    case ColourSpace::kLab: {
      const double lr = Linear(r), lg = Linear(g), lb = Linear(b);
      const double x = (0.4124 * lr + 0.3576 * lg + 0.1805 * lb) / 0.95047;
      const double y = 0.2126 * lr + 0.7152 * lg + 0.0722 * lb;
      const double z = (0.0193 * lr + 0.1192 * lg + 0.9505 * lb) / 1.08883;
      const double fx = LabF(x), fy = LabF(y), fz = LabF(z);
      const double l = 116.0 * fy - 16.0;
      const double a = 500.0 * (fx - fy);
      const double bb = 200.0 * (fy - fz);
      // L in [0, 100]; a and b of sRGB colours within about [-110, 110].
      return {l / 100.0, (a + 110.0) / 220.0, (bb + 110.0) / 220.0};
    }
    case ColourSpace::kYCbCr: {
      const double y = 0.299 * r + 0.587 * g + 0.114 * b;
      const double cb = 0.5 - 0.168736 * r - 0.331264 * g + 0.5 * b;
      const double cr = 0.5 + 0.5 * r - 0.418688 * g - 0.081312 * b;
      return {y, cb, cr};
    }
  }
  return {r, g, b};
}

std::vector<float> ColourHistogram(const PointCloud& cloud,
                                   const ColourParams& params) {
  if (!cloud.has_colors()) return {};
  const int bins = params.bins;
  std::vector<double> h(ColourHistogramLength(params), 0.0);
  size_t n = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!IsFinite(cloud.points[i])) continue;
    const std::array<double, 3> c =
        ConvertColour(cloud.colors[i], params.space);
    const int b0 = Bin(c[0], bins), b1 = Bin(c[1], bins), b2 = Bin(c[2], bins);
    if (params.joint) {
      h[static_cast<size_t>((b0 * bins + b1) * bins + b2)] += 1.0;
    } else {
      h[static_cast<size_t>(b0)] += 1.0;
      h[static_cast<size_t>(bins + b1)] += 1.0;
      h[static_cast<size_t>(2 * bins + b2)] += 1.0;
    }
    ++n;
  }
  if (n == 0) return {};
  const double total = (params.joint ? 1.0 : 3.0) * static_cast<double>(n);
  std::vector<float> out(h.size());
  for (size_t i = 0; i < h.size(); ++i) {
    out[i] = static_cast<float>(h[i] / total);
  }
  return out;
}

}  // namespace engram::perception
