#include "common/cell/safety_envelope.h"

#include <cstdlib>
#include <limits>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::cell {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;

CellConfig TestCell() {
  CellConfig cell;
  cell.workspace.x_min_m = 0.14;
  cell.workspace.x_max_m = 0.49;
  cell.workspace.y_min_m = -0.45;
  cell.workspace.y_max_m = 0.45;
  cell.workspace.z_max_m = 0.28;
  cell.safety_envelope = SafetyEnvelope{0.25, -0.005, 1.0};
  return cell;
}

TEST(SafetyEnvelopeTest, BoxIsTheWorkspaceGrownByTheMargin) {
  const EnvelopeBox box = SafetyEnvelopeBox(TestCell());
  EXPECT_LT((box.min_m - Eigen::Vector3d(-0.11, -0.70, -0.005)).norm(), 1e-12);
  EXPECT_LT((box.max_m - Eigen::Vector3d(0.74, 0.70, 1.0)).norm(), 1e-12);
}

TEST(SafetyEnvelopeTest, InsideIncludesTheBoundary) {
  const CellConfig cell = TestCell();
  EXPECT_TRUE(ToolTipInsideEnvelope(cell, Eigen::Vector3d(0.3, 0.0, 0.1)));
  const EnvelopeBox box = SafetyEnvelopeBox(cell);
  EXPECT_TRUE(ToolTipInsideEnvelope(cell, box.min_m));
  EXPECT_TRUE(ToolTipInsideEnvelope(cell, box.max_m));
  EXPECT_TRUE(ToolTipInsideEnvelope(cell, Eigen::Vector3d(-0.1099, 0.6999, -0.0049)));
  EXPECT_THAT(DescribeEnvelopeViolation(cell, Eigen::Vector3d(0.3, 0.0, 0.1)), IsEmpty());
}

TEST(SafetyEnvelopeTest, OutsideOnEveryFaceIsNamed) {
  const CellConfig cell = TestCell();
  struct Case {
    Eigen::Vector3d tip;
    std::string reason;
  };
  for (const Case& c :
       {Case{{0.75, 0.0, 0.1}, "x 0.750 m > 0.740 m (workspace x max 0.490 + margin 0.250)"},
        Case{{-0.12, 0.0, 0.1}, "x -0.120 m < -0.110 m"}, Case{{0.3, 0.71, 0.1}, "y 0.710 m > 0.700 m"},
        Case{{0.3, -0.71, 0.1}, "y -0.710 m < -0.700 m"},
        Case{{0.3, 0.0, -0.006}, "z -0.006 m < -0.005 m (safety_envelope.z_min_m)"},
        Case{{0.3, 0.0, 1.01}, "z 1.010 m > 1.000 m (safety_envelope.z_max_m)"}}) {
    EXPECT_FALSE(ToolTipInsideEnvelope(cell, c.tip)) << c.reason;
    EXPECT_THAT(DescribeEnvelopeViolation(cell, c.tip), HasSubstr(c.reason));
  }
  const std::string both = DescribeEnvelopeViolation(cell, Eigen::Vector3d(0.8, 0.0, 1.2));
  EXPECT_THAT(both, HasSubstr("x 0.800"));
  EXPECT_THAT(both, HasSubstr("z 1.200"));
}

TEST(SafetyEnvelopeTest, NanIsOutside) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(ToolTipInsideEnvelope(TestCell(), Eigen::Vector3d(0.3, nan, 0.1)));
  EXPECT_THAT(DescribeEnvelopeViolation(TestCell(), Eigen::Vector3d(0.3, nan, 0.1)),
              HasSubstr("y is not a number"));
}

TEST(SafetyEnvelopeTest, ShippedCellsUseTheirOwnEnvelope) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  const std::string dir =
      (root != nullptr && root[0] != '\0' ? std::string(root) : std::string(".")) + "/deploy/cells/";
  for (const std::string name : {"sim_default", "pro630_lab"}) {
    absl::StatusOr<CellConfig> cell = LoadCellConfigFile(dir + name + ".yaml");
    ASSERT_TRUE(cell.ok()) << cell.status();
    CellConfig narrow = *cell;
    narrow.safety_envelope.margin_xy_m = 0.0;
    const Eigen::Vector3d just_outside_workspace(cell->workspace.x_max_m + 0.1, 0.0, 0.2);
    EXPECT_TRUE(ToolTipInsideEnvelope(*cell, just_outside_workspace)) << name;
    EXPECT_FALSE(ToolTipInsideEnvelope(narrow, just_outside_workspace)) << name;
  }
}

}  // namespace
}  // namespace exs2d::cell
