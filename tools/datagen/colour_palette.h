// The colours of generated objects: colour families, and per category the
// weighted palette of each part.
//
// Why: the category model's colour component is weighed on generated data,
// so generated colours must be as uninformative as real ones. Real mugs,
// cups, bowls and plates come in the same white, red, blue and black; cans
// and bottles carry labels of any colour; only a few categories (bananas,
// lemons, oranges) have a characteristic hue, and even theirs varies with
// ripeness. So the families are few and shared: each is a box in HSV, and a
// category's palette is a weighted list of families, most of them used by
// many categories. An instance draws a family per part, then a colour
// uniformly inside the family's box. docs/datagen.md lists the table.
// Pure functions of the Rng; the tables are immutable, thread-safe.
#ifndef ENGRAM_TOOLS_DATAGEN_COLOUR_PALETTE_H_
#define ENGRAM_TOOLS_DATAGEN_COLOUR_PALETTE_H_

#include <string>
#include <string_view>
#include <vector>

#include "common/random.h"
#include "perception/point_cloud.h"

namespace engram::datagen {

/// A family of surface colours: a box in HSV. Hue in degrees, wrapping
/// through 0 when hue_lo > hue_hi (red: 350 to 10); saturation and value in
/// [0, 1].
struct ColourFamily {
  const char* name;
  double hue_lo, hue_hi;
  double saturation_lo, saturation_hi;
  double value_lo, value_hi;
};

/// Every family, in the order docs/datagen.md lists them.
const std::vector<ColourFamily>& ColourFamilies();

/// The family called `name`, or nullptr.
const ColourFamily* FindColourFamily(std::string_view name);

/// sRGB of (hue degrees, saturation, value), each channel rounded.
perception::Rgb HsvToRgb(double hue, double saturation, double value);

/// A colour drawn uniformly inside `family`'s HSV box (three draws).
perception::Rgb DrawColour(const ColourFamily& family, Rng& rng);

/// One choice of a palette.
struct PaletteEntry {
  const char* family;
  double weight;
};

/// How one part of an object is coloured: with probability
/// `same_probability` the colour of the earlier part `same_as` (a mug's
/// handle, usually the body's), else a family drawn from `palette` by
/// weight and a colour inside it.
struct PartPalette {
  const char* part;
  std::vector<PaletteEntry> palette;
  const char* same_as = nullptr;
  double same_probability = 0.0;
};

/// The category used for anything the table does not list: one part, any
/// family but glass.
inline constexpr const char* kUnknownColourCategory = "unknown";

/// The parts of `category`, the base part (the one most of the object
/// shows) first; nullptr if the table does not list it. The table holds
/// the household categories, the YCB objects (ycb_*), "table", "floor" and
/// kUnknownColourCategory.
const std::vector<PartPalette>* CategoryPalette(const std::string& category);

/// Every category of the table, sorted.
std::vector<std::string> PaletteCategories();

/// The colour drawn for one part.
struct PartColour {
  std::string part;
  std::string family;
  perception::Rgb rgb = {0, 0, 0};
};

/// Draws every part of `category` in the table's order (the palette of
/// kUnknownColourCategory for a category not in it): per part one uniform
/// for `same_as` (when the part has one), one for the family, three for the
/// colour (none when the part takes an earlier one's).
std::vector<PartColour> DrawPartColours(const std::string& category, Rng& rng);

}  // namespace engram::datagen

#endif  // ENGRAM_TOOLS_DATAGEN_COLOUR_PALETTE_H_
