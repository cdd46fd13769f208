// Named colours and nearest-colour lookup in CIE Lab (D65), used to name an object's colour from heightmap
// pixels. The palette comes from config; DefaultRavensPalette() is Ravens' Tableau palette (docs/architecture.md §5,
// reference/ravens-cliport-tasks.md §2.0).
//
// Lab distance is plain CIE76 ΔE, with lightness down-weighted (`lightness_weight`) because shading under
// the renderer's (or the room's) light changes L far more than it changes hue.
//
// Thread-safety: immutable after Create.
#ifndef EXS2D_SERVICES_GROUNDING_PERCEPTION_COLOR_PALETTE_H_
#define EXS2D_SERVICES_GROUNDING_PERCEPTION_COLOR_PALETTE_H_

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::grounding {

struct NamedColor {
  std::string name;
  cv::Vec3b rgb;
};

// Lab (L in 0..100) of an 8-bit sRGB colour.
cv::Vec3f RgbToLab(const cv::Vec3b& rgb);

class ColorPalette {
 public:
  // INVALID_ARGUMENT for an empty palette, an empty or duplicate name, or a weight outside (0, 1].
  static absl::StatusOr<ColorPalette> Create(std::vector<NamedColor> colors, double lightness_weight = 0.5);

  const std::vector<NamedColor>& colors() const { return colors_; }
  int size() const { return static_cast<int>(colors_.size()); }
  // Index of `name`, or -1.
  int IndexOf(absl::string_view name) const;

  struct Match {
    int index = -1;
    double distance = 0.0;  // Weighted ΔE to the matched entry.
  };
  Match Nearest(const cv::Vec3f& lab) const;
  double Distance(const cv::Vec3f& lab, int index) const;

 private:
  ColorPalette(std::vector<NamedColor> colors, std::vector<cv::Vec3f> labs, double lightness_weight)
      : colors_(std::move(colors)), labs_(std::move(labs)), lightness_weight_(lightness_weight) {}

  std::vector<NamedColor> colors_;
  std::vector<cv::Vec3f> labs_;
  double lightness_weight_;
};

// Ravens' COLORS: blue, red, green, orange, yellow, purple, pink, cyan, brown, gray, white.
std::vector<NamedColor> RavensTableauColors();

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_PERCEPTION_COLOR_PALETTE_H_
