// ColourHistogram: an object's colours as a histogram, the colour component
// beside GOOD's shape in the category model (docs/descriptors.md, "Colour").
//
// Each point's colour is converted to a colour space and binned; the result
// sums to 1 over its bins. Marginal histograms keep one histogram of `bins`
// per channel (3 x bins values, each channel summing to 1/3); joint
// histograms one of bins^3 cells. Channels are binned over their full range
// (hue circularly). Which space and how many bins is measured in
// docs/evaluation.md; the default is that measurement's choice.
// Pure functions; thread-safe.
#ifndef ENGRAM_PERCEPTION_COLOUR_HISTOGRAM_H_
#define ENGRAM_PERCEPTION_COLOUR_HISTOGRAM_H_

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::perception {

enum class ColourSpace {
  kRgb,
  /// Hue, saturation, value.
  kHsv,
  /// CIE L*a*b* (sRGB, D65).
  kLab,
  /// YCbCr (ITU-R BT.601, full range).
  kYCbCr,
};

struct ColourParams {
  ColourSpace space = ColourSpace::kHsv;
  int bins = 8;
  /// One bins^3 histogram instead of three of `bins`.
  bool joint = false;
};

/// "rgb", "hsv", "lab", "ycbcr".
std::string_view ColourSpaceName(ColourSpace space);
/// Parses "SPACE:BINS" or "SPACE:BINS:joint" (e.g. "hsv:8"); InvalidArgument
/// otherwise (bins in 2..32, joint bins up to 12).
StatusOr<ColourParams> ParseColourParams(std::string_view text);
/// The inverse of ParseColourParams.
std::string ColourParamsName(const ColourParams& params);
/// 3 * bins, or bins^3 when joint.
size_t ColourHistogramLength(const ColourParams& params);

/// The colour of `rgb` in `space`, each channel scaled to [0, 1).
std::array<double, 3> ConvertColour(const Rgb& rgb, ColourSpace space);

/// The histogram of the cloud's colours (of its finite points). Empty when
/// the cloud has no colours or no finite point.
std::vector<float> ColourHistogram(const PointCloud& cloud,
                                   const ColourParams& params);

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_COLOUR_HISTOGRAM_H_
