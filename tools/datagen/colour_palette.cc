#include "tools/datagen/colour_palette.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "common/check.h"

namespace engram::datagen {
namespace {

using Palette = std::vector<PaletteEntry>;

// Palettes shared by several categories: what a kind of material or print
// comes in, whatever the object.

// Glazed ceramics and enamel: mugs, cups, bowls, teapots.
const Palette& Ceramic() {
  static const auto* p = new Palette{
      {"white", 0.32}, {"black", 0.10},  {"red", 0.10},   {"blue", 0.12},
      {"green", 0.07}, {"yellow", 0.04}, {"pink", 0.05},  {"grey", 0.08},
      {"beige", 0.06}, {"brown", 0.04},  {"orange", 0.02}};
  return *p;
}

// Printed card, labels and covers: any colour.
const Palette& Print() {
  static const auto* p = new Palette{
      {"red", 0.15},    {"blue", 0.14},  {"green", 0.10},  {"yellow", 0.10},
      {"orange", 0.08}, {"white", 0.10}, {"black", 0.10},  {"purple", 0.06},
      {"brown", 0.05},  {"pink", 0.05},  {"silver", 0.04}, {"beige", 0.03}};
  return *p;
}

// Moulded plastic caps, lids, buttons.
const Palette& Plastic() {
  static const auto* p = new Palette{
      {"white", 0.25}, {"red", 0.15},    {"blue", 0.15},   {"black", 0.15},
      {"green", 0.10}, {"yellow", 0.05}, {"silver", 0.10}, {"orange", 0.05}};
  return *p;
}

// Phones and remotes.
const Palette& Electronics() {
  static const auto* p = new Palette{
      {"black", 0.45}, {"grey", 0.20}, {"silver", 0.12}, {"white", 0.12},
      {"blue", 0.05},  {"pink", 0.03}, {"red", 0.03}};
  return *p;
}

// Cutlery: steel, some plastic.
const Palette& Cutlery() {
  static const auto* p = new Palette{
      {"silver", 0.80}, {"white", 0.05}, {"black", 0.05}, {"red", 0.03},
      {"blue", 0.03},   {"green", 0.02}, {"grey", 0.02}};
  return *p;
}

// Pots and pans: steel, non-stick, enamel.
const Palette& Cookware() {
  static const auto* p = new Palette{
      {"silver", 0.45}, {"black", 0.20},  {"red", 0.10},  {"grey", 0.10},
      {"blue", 0.05},   {"orange", 0.05}, {"green", 0.05}};
  return *p;
}

// Handles and grips: plastic, wood, rubber, steel.
const Palette& Grip() {
  static const auto* p = new Palette{
      {"black", 0.50}, {"brown", 0.20}, {"silver", 0.10}, {"red", 0.08},
      {"white", 0.05}, {"blue", 0.04},  {"yellow", 0.03}};
  return *p;
}

// Drinking glass: clear (a pale grey-green), sometimes tinted.
const Palette& Glassware() {
  static const auto* p = new Palette{{"glass", 0.75},
                                     {"green", 0.08},
                                     {"blue", 0.07},
                                     {"brown", 0.05},
                                     {"pink", 0.05}};
  return *p;
}

Palette Only(const char* family) { return {{family, 1.0}}; }

// Cups and mugs: the inside is often the body's glaze, else white; the
// handle nearly always the body's.
std::vector<PartPalette> HandledCupParts() {
  return {{"body", Ceramic()},
          {"inside", {{"white", 0.8}, {"black", 0.2}}, "body", 0.6},
          {"handle", Ceramic(), "body", 0.85}};
}

const std::map<std::string, std::vector<PartPalette>>& Table() {
  static const auto* table = new std::map<std::string,
                                          std::vector<PartPalette>>{
      // Fruit: the categories with a characteristic hue, varying with
      // ripeness.
      {"apple", {{"skin", {{"red", 0.55}, {"green", 0.30}, {"yellow", 0.15}}}}},
      {"banana",
       {{"peel", {{"yellow", 0.70}, {"green", 0.15}, {"brown", 0.15}}},
        {"tips", {{"brown", 0.60}, {"black", 0.40}}}}},
      {"lemon",
       {{"peel", {{"yellow", 0.85}, {"green", 0.15}}},
        {"tips", Only("green"), "peel", 0.7}}},
      {"orange",
       {{"peel", {{"orange", 0.85}, {"yellow", 0.10}, {"green", 0.05}}}}},
      {"pear",
       {{"skin",
         {{"green", 0.50}, {"yellow", 0.30}, {"brown", 0.15}, {"red", 0.05}}},
        {"stem", Only("brown")}}},
      // Containers.
      {"bottle",
       {{"body",
         {{"glass", 0.35},
          {"green", 0.15},
          {"brown", 0.15},
          {"blue", 0.10},
          {"white", 0.10},
          {"red", 0.05},
          {"black", 0.05},
          {"grey", 0.05}}},
        {"label", Print(), "body", 0.35},
        {"cap", Plastic()}}},
      {"bowl",
       {{"body", Ceramic()},
        {"inside",
         {{"white", 0.6}, {"black", 0.2}, {"beige", 0.2}},
         "body",
         0.7}}},
      {"can", {{"label", Print()}, {"ends", Only("silver")}}},
      {"cup", HandledCupParts()},
      {"glass", {{"body", Glassware()}}},
      {"jar",
       {{"body",
         {{"glass", 0.30},
          {"red", 0.15},
          {"orange", 0.10},
          {"brown", 0.15},
          {"green", 0.10},
          {"yellow", 0.10},
          {"white", 0.05},
          {"beige", 0.05}}},
        {"label", Print(), "body", 0.4},
        {"lid",
         {{"gold", 0.30},
          {"silver", 0.25},
          {"red", 0.15},
          {"white", 0.10},
          {"black", 0.10},
          {"green", 0.05},
          {"blue", 0.05}}}}},
      {"mug", HandledCupParts()},
      {"plate",
       {{"body",
         {{"white", 0.50},
          {"beige", 0.10},
          {"blue", 0.08},
          {"black", 0.07},
          {"grey", 0.07},
          {"red", 0.05},
          {"green", 0.05},
          {"yellow", 0.03},
          {"brown", 0.03},
          {"pink", 0.02}}},
        {"inside", {{"white", 0.8}, {"beige", 0.2}}, "body", 0.85}}},
      {"teapot",
       {{"body", Ceramic()},
        {"lid", Ceramic(), "body", 0.8},
        {"handle", Ceramic(), "body", 0.9},
        {"spout", Ceramic(), "body", 0.95}}},
      {"wine_glass",
       {{"body", {{"glass", 0.92}, {"grey", 0.04}, {"green", 0.04}}}}},
      // Cookware.
      {"cooking_pot",
       {{"body", Cookware()},
        {"inside",
         {{"silver", 0.5}, {"black", 0.3}, {"grey", 0.2}},
         "body",
         0.6},
        {"handle", Grip(), "body", 0.4}}},
      {"frying_pan",
       {{"body",
         {{"black", 0.50},
          {"grey", 0.20},
          {"silver", 0.15},
          {"red", 0.10},
          {"blue", 0.05}}},
        {"inside",
         {{"black", 0.6}, {"grey", 0.25}, {"silver", 0.15}},
         "body",
         0.3},
        {"handle", Grip(), "body", 0.3}}},
      // Cutlery and tools.
      {"fork", {{"head", Cutlery()}, {"handle", Grip(), "head", 0.8}}},
      {"knife", {{"blade", Only("silver")}, {"handle", Grip()}}},
      {"spoon", {{"head", Cutlery()}, {"handle", Grip(), "head", 0.8}}},
      {"hammer",
       {{"handle",
         {{"brown", 0.30},
          {"black", 0.30},
          {"red", 0.12},
          {"yellow", 0.10},
          {"orange", 0.10},
          {"blue", 0.05},
          {"green", 0.03}}},
        {"head", {{"silver", 0.6}, {"black", 0.3}, {"grey", 0.1}}}}},
      // Boxes, books, electronics.
      {"book",
       {{"cover", Print()}, {"pages", {{"white", 0.6}, {"beige", 0.4}}}}},
      {"cell_phone",
       {{"case", Electronics()},
        {"screen", Only("black")},
        {"camera", {{"black", 0.7}, {"grey", 0.3}}}}},
      {"cereal_box",
       {{"front", Print()},
        {"sides",
         {{"white", 0.5},
          {"beige", 0.2},
          {"yellow", 0.1},
          {"red", 0.1},
          {"blue", 0.1}},
         "front",
         0.6}}},
      {"marker",
       {{"barrel",
         {{"white", 0.50},
          {"black", 0.20},
          {"grey", 0.15},
          {"silver", 0.10},
          {"yellow", 0.05}}},
        {"cap",
         {{"black", 0.20},
          {"red", 0.15},
          {"blue", 0.15},
          {"green", 0.12},
          {"yellow", 0.08},
          {"orange", 0.08},
          {"purple", 0.07},
          {"pink", 0.07},
          {"brown", 0.04},
          {"grey", 0.04}}},
        {"tip", Only("black"), "cap", 0.9}}},
      {"remote_control",
       {{"body",
         {{"black", 0.6}, {"grey", 0.2}, {"silver", 0.1}, {"white", 0.1}}},
        {"buttons", Plastic()}}},
      // The scene's furniture.
      {"table",
       {{"top",
         {{"brown", 0.40},
          {"beige", 0.20},
          {"white", 0.15},
          {"grey", 0.15},
          {"black", 0.10}}}}},
      {"floor", {{"floor", {{"grey", 0.4}, {"beige", 0.3}, {"brown", 0.3}}}}},
      // The YCB objects: their real colour, one part (the meshes carry no
      // part labels and the shared folders no texture images).
      {"ycb_banana", {{"body", {{"yellow", 0.9}, {"brown", 0.1}}}}},
      {"ycb_chips_can", {{"body", Only("red")}}},
      {"ycb_cracker_box", {{"body", Only("red")}}},
      {"ycb_foam_brick", {{"body", Only("red")}}},
      {"ycb_gelatin_box", {{"body", Only("red")}}},
      {"ycb_hammer", {{"body", {{"black", 0.6}, {"silver", 0.4}}}}},
      {"ycb_master_chef_can", {{"body", Only("blue")}}},
      {"ycb_medium_clamp", {{"body", {{"black", 0.5}, {"orange", 0.5}}}}},
      {"ycb_mustard_bottle", {{"body", Only("yellow")}}},
      {"ycb_pear", {{"body", {{"green", 0.6}, {"yellow", 0.4}}}}},
      {"ycb_potted_meat_can", {{"body", Only("blue")}}},
      {"ycb_power_drill", {{"body", {{"black", 0.6}, {"yellow", 0.4}}}}},
      {"ycb_scissors",
       {{"body", {{"red", 0.4}, {"blue", 0.3}, {"black", 0.3}}}}},
      {"ycb_strawberry", {{"body", Only("red")}}},
      {"ycb_tennis_ball", {{"body", {{"yellow", 0.8}, {"green", 0.2}}}}},
      {"ycb_tomato_soup_can", {{"body", {{"red", 0.8}, {"white", 0.2}}}}},
      {kUnknownColourCategory,
       {{"body",
         {{"white", 1},
          {"black", 1},
          {"grey", 1},
          {"silver", 1},
          {"red", 1},
          {"pink", 1},
          {"orange", 1},
          {"brown", 1},
          {"beige", 1},
          {"gold", 1},
          {"yellow", 1},
          {"green", 1},
          {"blue", 1},
          {"purple", 1}}}}},
  };
  return *table;
}

double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

}  // namespace

const std::vector<ColourFamily>& ColourFamilies() {
  // Hue (degrees), saturation, value. White, black and grey take any hue;
  // their low saturation keeps them neutral.
  static const auto* families = new std::vector<ColourFamily>{
      {"white", 0, 360, 0.00, 0.08, 0.85, 0.97},
      {"black", 0, 360, 0.00, 0.25, 0.06, 0.18},
      {"grey", 0, 360, 0.00, 0.08, 0.35, 0.72},
      {"silver", 190, 230, 0.02, 0.10, 0.62, 0.85},
      {"glass", 90, 170, 0.03, 0.12, 0.72, 0.90},
      {"red", 350, 8, 0.65, 0.95, 0.45, 0.90},
      {"pink", 320, 350, 0.25, 0.55, 0.80, 0.97},
      {"orange", 18, 36, 0.75, 1.00, 0.80, 1.00},
      {"brown", 15, 38, 0.45, 0.75, 0.20, 0.50},
      {"beige", 30, 50, 0.15, 0.35, 0.72, 0.92},
      {"gold", 40, 52, 0.45, 0.70, 0.62, 0.85},
      {"yellow", 46, 62, 0.60, 0.95, 0.80, 1.00},
      {"green", 75, 150, 0.40, 0.85, 0.35, 0.80},
      {"blue", 200, 235, 0.50, 0.90, 0.35, 0.85},
      {"purple", 265, 295, 0.40, 0.75, 0.35, 0.75},
  };
  return *families;
}

const ColourFamily* FindColourFamily(std::string_view name) {
  for (const ColourFamily& f : ColourFamilies()) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

perception::Rgb HsvToRgb(double hue, double saturation, double value) {
  const double h = std::fmod(std::fmod(hue, 360.0) + 360.0, 360.0) / 60.0;
  const double s = Clamp01(saturation), v = Clamp01(value);
  const double c = v * s;
  const double x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0));
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  const double m = v - c;
  auto channel = [m](double k) {
    return static_cast<uint8_t>(std::lround(255.0 * Clamp01(k + m)));
  };
  return {channel(r), channel(g), channel(b)};
}

perception::Rgb DrawColour(const ColourFamily& f, Rng& rng) {
  const double span =
      f.hue_hi >= f.hue_lo ? f.hue_hi - f.hue_lo : f.hue_hi + 360 - f.hue_lo;
  const double hue = f.hue_lo + span * rng.Uniform();
  const double s = rng.Uniform(f.saturation_lo, f.saturation_hi);
  const double v = rng.Uniform(f.value_lo, f.value_hi);
  return HsvToRgb(hue, s, v);
}

const std::vector<PartPalette>* CategoryPalette(const std::string& category) {
  const auto it = Table().find(category);
  return it == Table().end() ? nullptr : &it->second;
}

std::vector<std::string> PaletteCategories() {
  std::vector<std::string> names;
  for (const auto& [name, parts] : Table()) names.push_back(name);
  return names;
}

std::vector<PartColour> DrawPartColours(const std::string& category, Rng& rng) {
  const std::vector<PartPalette>* parts = CategoryPalette(category);
  if (parts == nullptr) parts = CategoryPalette(kUnknownColourCategory);
  std::vector<PartColour> out;
  for (const PartPalette& part : *parts) {
    if (part.same_as != nullptr) {
      const bool same = rng.Uniform() < part.same_probability;
      const auto earlier = std::find_if(
          out.begin(), out.end(),
          [&](const PartColour& c) { return c.part == part.same_as; });
      KS_CHECK(earlier != out.end())
          << category << ": part " << part.part << " follows unknown part "
          << part.same_as;
      if (same) {
        out.push_back({part.part, earlier->family, earlier->rgb});
        continue;
      }
    }
    double total = 0;
    for (const PaletteEntry& e : part.palette) total += e.weight;
    double pick = rng.Uniform() * total;
    const PaletteEntry* chosen = &part.palette.back();
    for (const PaletteEntry& e : part.palette) {
      if (pick < e.weight) {
        chosen = &e;
        break;
      }
      pick -= e.weight;
    }
    const ColourFamily* family = FindColourFamily(chosen->family);
    KS_CHECK(family != nullptr)
        << category << ": unknown colour family " << chosen->family;
    out.push_back({part.part, family->name, DrawColour(*family, rng)});
  }
  return out;
}

}  // namespace engram::datagen
