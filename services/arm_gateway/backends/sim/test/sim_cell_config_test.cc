#include "services/arm_gateway/backends/sim/sim_cell_config.h"

#include <cmath>

#include "common/cell/workspace_bounds_of.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/sim/sim_world.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"
#include "sim/tasks/task_family.h"

namespace exs2d::arm_gateway::sim {
namespace {

// The task library reads no cell files, so the workspace an episode generated without a cell lies in is the
// default cell's: it must stay the shipped file's, or such episodes would lie elsewhere than the cell's.
TEST(SimCellConfigTest, TheTaskLibrarysDefaultWorkspaceIsTheDefaultCells) {
  auto cell = cell::LoadCellConfigFile(testing::SourcePath("deploy/cells/sim_default.yaml"));
  ASSERT_TRUE(cell.ok()) << cell.status();
  EXPECT_EQ(cell::BoundsOf(cell->workspace), ::exs2d::sim::tasks::kDefaultCellWorkspace);
  EXPECT_EQ(::exs2d::sim::tasks::GenerateOptions().workspace, ::exs2d::sim::tasks::kDefaultCellWorkspace);
}

TEST(SimCellConfigTest, DefaultCellYamlBuildsAWorldWithItsGeometry) {
  auto cell = cell::LoadCellConfigFile(testing::SourcePath("deploy/cells/sim_default.yaml"));
  ASSERT_TRUE(cell.ok()) << cell.status();
  SimCellOptions options;
  options.depth_noise_stddev_m = 0.002;
  auto config = SimWorldConfigFromCell(*cell, options);
  ASSERT_TRUE(config.ok()) << config.status();
  ASSERT_EQ(config->arms.size(), 2u);
  EXPECT_EQ(config->arms[0].name, "left");
  EXPECT_NEAR(config->arms[0].base_pose.position_m.y(), 0.25, 1e-12);
  EXPECT_NEAR(config->arms[1].base_pose.position_m.y(), -0.25, 1e-12);
  EXPECT_FALSE(config->arms[0].urdf_xml.empty());
  EXPECT_NEAR(config->camera.pose.position_m.z(), 0.90, 1e-12);
  EXPECT_EQ(config->camera.intrinsics.width_px, 640);
  EXPECT_NEAR(config->camera.intrinsics.fy_px, 450.0, 1e-12);
  EXPECT_NEAR(config->camera.intrinsics.depth_max_m, 10.0, 1e-12);
  EXPECT_NEAR(config->camera.depth_noise_stddev_m, 0.002, 1e-12);
  // Looking straight down: the optical z axis is world -z.
  EXPECT_NEAR((config->camera.pose.orientation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1e-9);
  EXPECT_NEAR(config->table.pose.position_m.z() + 0.5 * config->table.size_m.z(), 0.0, 1e-12);

  auto world = SimWorld::Create(*config);
  ASSERT_TRUE(world.ok()) << world.status();
  // The cell's home (its park pose, tool down) is where the arms start.
  const std::vector<ArmState> arms = (*world)->ArmStates();
  ASSERT_EQ(arms[0].positions_rad.size(), 6u);
  EXPECT_NEAR(arms[0].positions_rad[2], cell->arms[0].park_joints_rad[2], 1e-9);
  EXPECT_NEAR((arms[0].tool_pose.orientation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1e-6);
}

TEST(SimCellConfigTest, MissingUrdfIsNotFound) {
  auto cell = cell::LoadCellConfigFile(testing::SourcePath("deploy/cells/sim_default.yaml"));
  ASSERT_TRUE(cell.ok()) << cell.status();
  cell->arms[1].urdf_path = "/nonexistent/pro630.urdf";
  auto config = SimWorldConfigFromCell(*cell);
  EXPECT_EQ(config.status().code(), absl::StatusCode::kNotFound);
}

TEST(SimCellConfigTest, EmptyHomeMeansTheMiddleOfTheJointLimits) {
  auto config = testing::DefaultCellConfig();
  ASSERT_TRUE(config.ok()) << config.status();
  config->arms[0].park_joints_rad.clear();
  auto world = SimWorld::Create(*config);
  ASSERT_TRUE(world.ok()) << world.status();
  // J2 -270..90 and J4 -260..80 deg have their middle at -90: the upright pose.
  const std::vector<double> q = (*world)->ArmStates()[0].positions_rad;
  const std::vector<double> upright = testing::UprightJoints();
  for (size_t j = 0; j < q.size(); ++j) EXPECT_NEAR(q[j], upright[j], 1e-6) << j;
}

}  // namespace
}  // namespace exs2d::arm_gateway::sim
