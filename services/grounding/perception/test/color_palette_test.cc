#include "services/grounding/perception/color_palette.h"

#include <gtest/gtest.h>

namespace exs2d::grounding {
namespace {

TEST(ColorPaletteTest, EveryTableauColourIsItsOwnNearestEntry) {
  const auto palette = ColorPalette::Create(RavensTableauColors());
  ASSERT_TRUE(palette.ok());
  for (int i = 0; i < palette->size(); ++i) {
    EXPECT_EQ(palette->Nearest(RgbToLab(palette->colors()[i].rgb)).index, i) << palette->colors()[i].name;
  }
}

TEST(ColorPaletteTest, ShadedColoursKeepTheirName) {
  const auto palette = *ColorPalette::Create(RavensTableauColors());
  for (const char* name : {"red", "blue", "green", "orange", "yellow", "purple", "cyan"}) {
    const int i = palette.IndexOf(name);
    const cv::Vec3b rgb = palette.colors()[i].rgb;
    const cv::Vec3b darker(rgb[0] * 0.85, rgb[1] * 0.85, rgb[2] * 0.85);
    EXPECT_EQ(palette.Nearest(RgbToLab(darker)).index, i) << name;
  }
}

TEST(ColorPaletteTest, LabOfWhiteIsL100) {
  const cv::Vec3f lab = RgbToLab({255, 255, 255});
  EXPECT_NEAR(lab[0], 100.0, 0.01);
  EXPECT_NEAR(lab[1], 0.0, 0.01);
  EXPECT_NEAR(lab[2], 0.0, 0.01);
}

TEST(ColorPaletteTest, RejectsDuplicatesAndEmpty) {
  EXPECT_FALSE(ColorPalette::Create({}).ok());
  EXPECT_FALSE(ColorPalette::Create({{"red", {255, 0, 0}}, {"red", {250, 0, 0}}}).ok());
  EXPECT_FALSE(ColorPalette::Create({{"", {255, 0, 0}}}).ok());
}

}  // namespace
}  // namespace exs2d::grounding
