#include "services/grounding/perception/color_palette.h"

#include <cmath>
#include <limits>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"

namespace exs2d::grounding {
namespace {

double SrgbToLinear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

double LabF(double t) {
  constexpr double kDelta = 6.0 / 29.0;
  return t > kDelta * kDelta * kDelta ? std::cbrt(t) : t / (3.0 * kDelta * kDelta) + 4.0 / 29.0;
}

}  // namespace

cv::Vec3f RgbToLab(const cv::Vec3b& rgb) {
  const double r = SrgbToLinear(rgb[0] / 255.0);
  const double g = SrgbToLinear(rgb[1] / 255.0);
  const double b = SrgbToLinear(rgb[2] / 255.0);
  const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
  const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
  const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
  const double fx = LabF(x), fy = LabF(y), fz = LabF(z);
  return {static_cast<float>(116.0 * fy - 16.0), static_cast<float>(500.0 * (fx - fy)),
          static_cast<float>(200.0 * (fy - fz))};
}

absl::StatusOr<ColorPalette> ColorPalette::Create(std::vector<NamedColor> colors, double lightness_weight) {
  if (colors.empty()) return absl::InvalidArgumentError("colour palette is empty");
  if (!(lightness_weight > 0.0 && lightness_weight <= 1.0)) {
    return absl::InvalidArgumentError("palette lightness_weight must be in (0, 1]");
  }
  absl::flat_hash_set<std::string> names;
  std::vector<cv::Vec3f> labs;
  for (const NamedColor& c : colors) {
    if (c.name.empty()) return absl::InvalidArgumentError("palette colour with an empty name");
    if (!names.insert(c.name).second) {
      return absl::InvalidArgumentError(absl::StrCat("palette colour \"", c.name, "\" appears twice"));
    }
    labs.push_back(RgbToLab(c.rgb));
  }
  return ColorPalette(std::move(colors), std::move(labs), lightness_weight);
}

int ColorPalette::IndexOf(absl::string_view name) const {
  for (int i = 0; i < size(); ++i) {
    if (colors_[i].name == name) return i;
  }
  return -1;
}

double ColorPalette::Distance(const cv::Vec3f& lab, int index) const {
  const cv::Vec3f& ref = labs_[index];
  const double dl = lightness_weight_ * (lab[0] - ref[0]);
  const double da = lab[1] - ref[1];
  const double db = lab[2] - ref[2];
  return std::sqrt(dl * dl + da * da + db * db);
}

ColorPalette::Match ColorPalette::Nearest(const cv::Vec3f& lab) const {
  Match best{-1, std::numeric_limits<double>::infinity()};
  for (int i = 0; i < size(); ++i) {
    const double d = Distance(lab, i);
    if (d < best.distance) best = {i, d};
  }
  return best;
}

std::vector<NamedColor> RavensTableauColors() {
  return {{"blue", {78, 121, 167}},   {"red", {255, 87, 89}},     {"green", {89, 169, 79}},
          {"orange", {242, 142, 43}}, {"yellow", {237, 201, 72}}, {"purple", {176, 122, 161}},
          {"pink", {255, 157, 167}},  {"cyan", {118, 183, 178}},  {"brown", {156, 117, 95}},
          {"gray", {186, 176, 172}},  {"white", {255, 255, 255}}};
}

}  // namespace exs2d::grounding
