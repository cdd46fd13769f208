#include "services/grounding/test/synthetic_scene.h"

#include <cmath>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "services/grounding/perception/color_palette.h"

namespace exs2d::grounding::testing {
namespace {

Eigen::Vector2d Rotate(double yaw, const Eigen::Vector2d& v) {
  return {std::cos(yaw) * v.x() - std::sin(yaw) * v.y(), std::sin(yaw) * v.x() + std::cos(yaw) * v.y()};
}

}  // namespace

const std::vector<Eigen::Vector2d>& KitHolePositions() {
  static const auto* const kPositions = new std::vector<Eigen::Vector2d>{
      {-0.09, 0.045}, {0.0, 0.045}, {0.09, 0.045}, {-0.045, -0.045}, {0.045, -0.045}};
  return *kPositions;
}

cv::Vec3b PaletteRgb(const std::string& name) {
  for (const NamedColor& c : RavensTableauColors()) {
    if (c.name == name) return c.rgb;
  }
  std::abort();
}

const ShapeDefinition& FindShape(const std::string& label, ShapeKind kind) {
  for (const ShapeDefinition& s : BuiltinShapes()) {
    if (s.label == label && s.kind == kind) return s;
  }
  std::abort();
}

SyntheticScene& SyntheticScene::AddBlock(const std::string& color, double x, double y, double yaw, double base_z_m) {
  boxes_.push_back({{x, y, base_z_m + kBlockSizeM / 2}, {kBlockSizeM, kBlockSizeM, kBlockSizeM}, yaw, PaletteRgb(color)});
  domain::SceneObject o;
  o.id = absl::StrCat("block_", color, "_", truth_.size());
  o.category = domain::ObjectCategory::kBlock;
  o.color = color;
  o.pose = {x, y, yaw};
  o.top_height_m = base_z_m + kBlockSizeM;
  o.size_x_m = o.size_y_m = o.size_z_m = kBlockSizeM;
  truth_.push_back(o);
  return *this;
}

SyntheticScene& SyntheticScene::AddBowl(const std::string& color, double x, double y) {
  const cv::Vec3b rgb = PaletteRgb(color);
  const double r = kBowlDiameterM / 2;
  const double wall = 0.01;
  boxes_.push_back({{x, y, kBowlFloorM / 2}, {0.09, 0.09, kBowlFloorM}, M_PI / 4, rgb});
  boxes_.push_back({{x, y, kBowlFloorM / 2}, {0.09, 0.09, kBowlFloorM}, 0.0, rgb});
  constexpr int kSegments = 12;
  for (int i = 0; i < kSegments; ++i) {
    const double a = 2 * M_PI * i / kSegments;
    const double chord = 2 * r * std::tan(M_PI / kSegments);
    boxes_.push_back({{x + (r - wall / 2) * std::cos(a), y + (r - wall / 2) * std::sin(a), kBowlHeightM / 2},
                      {wall, chord, kBowlHeightM}, a, rgb});
  }
  domain::SceneObject o;
  o.id = absl::StrCat("bowl_", color, "_", truth_.size());
  o.category = domain::ObjectCategory::kBowl;
  o.color = color;
  o.pose = {x, y, 0.0};
  o.top_height_m = kBowlHeightM;
  o.size_x_m = o.size_y_m = kBowlDiameterM;
  o.size_z_m = kBowlHeightM;
  truth_.push_back(o);
  return *this;
}

SyntheticScene& SyntheticScene::AddZone(const std::string& color, double x, double y, double yaw) {
  const cv::Vec3b rgb = PaletteRgb(color);
  const double h = 0.001, border = 0.006, half = kZoneSizeM / 2;
  for (int side = 0; side < 4; ++side) {
    const double a = yaw + side * M_PI / 2;
    const Eigen::Vector2d c = Eigen::Vector2d(x, y) + Rotate(a, {half - border / 2, 0.0});
    boxes_.push_back({{c.x(), c.y(), h / 2}, {border, kZoneSizeM, h}, a, rgb});
  }
  domain::SceneObject o;
  o.id = absl::StrCat("zone_", color, "_", truth_.size());
  o.category = domain::ObjectCategory::kZone;
  o.color = color;
  o.pose = {x, y, yaw};
  o.top_height_m = h;
  o.size_x_m = o.size_y_m = kZoneSizeM;
  o.size_z_m = h;
  truth_.push_back(o);
  return *this;
}

void SyntheticScene::AddShape(const ShapeDefinition& shape, const cv::Vec3b& rgb, double x, double y, double yaw,
                              double z0, double height) {
  for (const Stroke& s : shape.strokes) {
    const Eigen::Vector2d c = Eigen::Vector2d(x, y) + Rotate(yaw, {s.center_x_m, s.center_y_m});
    boxes_.push_back({{c.x(), c.y(), z0 + height / 2}, {s.size_x_m, s.size_y_m, height}, yaw + s.yaw_rad, rgb});
  }
}

SyntheticScene& SyntheticScene::AddLetter(const std::string& color, const std::string& label, double x, double y,
                                          double yaw, double base_z_m) {
  AddShape(FindShape(label, ShapeKind::kLetter), PaletteRgb(color), x, y, yaw, base_z_m, kPieceHeightM);
  domain::SceneObject o;
  o.id = absl::StrCat("letter_", label, "_", truth_.size());
  o.category = domain::ObjectCategory::kLetter;
  o.color = color;
  o.label = label;
  o.pose = {x, y, yaw};
  o.top_height_m = base_z_m + kPieceHeightM;
  o.size_z_m = kPieceHeightM;
  truth_.push_back(o);
  return *this;
}

SyntheticScene& SyntheticScene::AddKit(double x, double y, double yaw, const std::vector<std::string>& hole_labels,
                                       const std::vector<double>& hole_yaws) {
  boxes_.push_back({{x, y, kKitHeightM / 2}, {0.28, 0.20, kKitHeightM}, yaw, PaletteRgb("brown")});
  domain::SceneObject kit;
  kit.id = absl::StrCat("kit_", truth_.size());
  kit.category = domain::ObjectCategory::kKit;
  kit.color = "brown";
  kit.pose = {x, y, yaw};
  kit.top_height_m = kit.size_z_m = kKitHeightM;
  kit.size_x_m = 0.28;
  kit.size_y_m = 0.20;
  truth_.push_back(kit);
  for (size_t i = 0; i < hole_labels.size() && i < KitHolePositions().size(); ++i) {
    const Eigen::Vector2d c = Eigen::Vector2d(x, y) + Rotate(yaw, KitHolePositions()[i]);
    const double hole_yaw = yaw + hole_yaws[i];
    ShapeDefinition marking = FindShape(hole_labels[i], ShapeKind::kKitShape);
    for (Stroke& stroke : marking.strokes) stroke.size_x_m += 0.004, stroke.size_y_m += 0.004;
    AddShape(marking, cv::Vec3b(51, 51, 51), c.x(), c.y(), hole_yaw, kKitHeightM, 0.001);
    domain::SceneObject hole;
    hole.id = absl::StrCat("kit_hole_", hole_labels[i], "_", truth_.size());
    hole.category = domain::ObjectCategory::kKitHole;
    hole.label = hole_labels[i];
    hole.pose = {c.x(), c.y(), hole_yaw};
    hole.top_height_m = kKitHeightM + 0.001;
    truth_.push_back(hole);
  }
  return *this;
}

SyntheticScene& SyntheticScene::AddKitPiece(const std::string& color, const std::string& label, double x, double y,
                                            double yaw, double base_z_m) {
  AddShape(FindShape(label, ShapeKind::kKitShape), PaletteRgb(color), x, y, yaw, base_z_m, kPieceHeightM);
  domain::SceneObject o;
  o.id = absl::StrCat("kit_piece_", label, "_", truth_.size());
  o.category = domain::ObjectCategory::kKitPiece;
  o.color = color;
  o.label = label;
  o.pose = {x, y, yaw};
  o.top_height_m = base_z_m + kPieceHeightM;
  o.size_z_m = kPieceHeightM;
  truth_.push_back(o);
  return *this;
}

Observation SyntheticScene::Render(const RenderOptions& options) const {
  return RenderScene(boxes_, DefaultCellCamera(), options);
}

}  // namespace exs2d::grounding::testing
