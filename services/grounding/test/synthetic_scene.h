// Test-only scene builder on top of the synthetic renderer: blocks, bowls, zones, letters, kits and kit
// pieces with the dimensions of the simulated task families (docs/architecture.md §5), each also recorded as ground truth
// (domain::SceneObject) so tests can compare grounding output with what was drawn.
//
// Dimensions: 0.04 m blocks; bowls 0.12 m outer with 0.035 m walls (12 wall segments on a floor); zones a
// 0.12 m square frame, 6 mm border, 1 mm high; letters and kit pieces extruded 0.02 m from the stroke tables;
// a 0.28 x 0.20 x 0.005 m brown kit with 5 dark 1 mm hole markings at Ravens' kit-frame hole positions.
#ifndef EXS2D_SERVICES_GROUNDING_TEST_SYNTHETIC_SCENE_H_
#define EXS2D_SERVICES_GROUNDING_TEST_SYNTHETIC_SCENE_H_

#include <string>
#include <vector>

#include "common/domain/scene.h"
#include "services/grounding/backends/classical/shape_library.h"
#include "services/grounding/test/synthetic_renderer.h"

namespace exs2d::grounding::testing {

inline constexpr double kBlockSizeM = 0.04;
inline constexpr double kBowlDiameterM = 0.12;
inline constexpr double kBowlHeightM = 0.035;
inline constexpr double kBowlFloorM = 0.004;
inline constexpr double kZoneSizeM = 0.12;
inline constexpr double kPieceHeightM = 0.02;
inline constexpr double kKitHeightM = 0.005;

// Kit-frame hole positions (Ravens assembling-kits).
const std::vector<Eigen::Vector2d>& KitHolePositions();

class SyntheticScene {
 public:
  // `color` is a Ravens palette name. `base_z_m` is the height the object stands on.
  SyntheticScene& AddBlock(const std::string& color, double x, double y, double yaw, double base_z_m = 0.0);
  SyntheticScene& AddBowl(const std::string& color, double x, double y);
  SyntheticScene& AddZone(const std::string& color, double x, double y, double yaw);
  SyntheticScene& AddLetter(const std::string& color, const std::string& label, double x, double y, double yaw,
                            double base_z_m = 0.0);
  // Kit at (x, y, yaw); hole i gets shape hole_labels[i] at yaw hole_yaws[i] (in the kit frame).
  SyntheticScene& AddKit(double x, double y, double yaw, const std::vector<std::string>& hole_labels,
                         const std::vector<double>& hole_yaws);
  SyntheticScene& AddKitPiece(const std::string& color, const std::string& label, double x, double y, double yaw,
                              double base_z_m = 0.0);

  const std::vector<RenderBox>& boxes() const { return boxes_; }
  const std::vector<domain::SceneObject>& truth() const { return truth_; }
  Observation Render(const RenderOptions& options = {}) const;

 private:
  void AddShape(const ShapeDefinition& shape, const cv::Vec3b& rgb, double x, double y, double yaw, double z0,
                double height);

  std::vector<RenderBox> boxes_;
  std::vector<domain::SceneObject> truth_;
};

cv::Vec3b PaletteRgb(const std::string& name);
const ShapeDefinition& FindShape(const std::string& label, ShapeKind kind);

}  // namespace exs2d::grounding::testing

#endif  // EXS2D_SERVICES_GROUNDING_TEST_SYNTHETIC_SCENE_H_
