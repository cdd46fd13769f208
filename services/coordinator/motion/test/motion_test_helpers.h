// Fixtures shared by the motion tests: the default cell, scene blocks, pick-and-place actions and subtasks.
// World frame, meters. Test-only (gtest's EXPECT_* report a cell that does not load).
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_TEST_MOTION_TEST_HELPERS_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_TEST_MOTION_TEST_HELPERS_H_

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "common/domain/subtask.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/round_planner.h"

namespace exs2d::coordinator::testing {

// A repository file, from the test's EXS2D_SOURCE_DIR (ctest sets it) or the working directory.
inline std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return (root != nullptr ? std::string(root) + "/" : std::string()) + relative;
}

// deploy/cells/sim_default.yaml with the given collision padding.
inline std::shared_ptr<const cell::CellModel> LoadCell(double padding_m) {
  absl::StatusOr<cell::CellConfig> config = cell::LoadCellConfigFile(SourcePath("deploy/cells/sim_default.yaml"));
  EXPECT_TRUE(config.ok()) << config.status();
  cell::CellModelOptions options;
  options.collision.padding_m = padding_m;
  absl::StatusOr<std::unique_ptr<cell::CellModel>> model = cell::CellModel::Create(*config, options);
  EXPECT_TRUE(model.ok()) << model.status();
  return std::shared_ptr<const cell::CellModel>(std::move(*model));
}

// A cube of `size` resting on the table at (x, y), axis-aligned.
inline robot::BoxObstacle Block(const std::string& name, double x, double y, double size = 0.04) {
  robot::BoxObstacle box;
  box.name = name;
  box.pose_in_world = robot::MakePoseXyzYaw(Eigen::Vector3d(x, y, size / 2.0), 0.0);
  box.size_m = Eigen::Vector3d(size, size, size);
  return box;
}

// Picks `object` at the centre of its top face and releases the tool tip at `place`.
inline PickPlaceAction Action(const std::string& id, const robot::BoxObstacle& object,
                              const Eigen::Vector3d& place, const std::string& target = "") {
  PickPlaceAction action;
  action.subtask_id = id;
  action.pick_position_m = object.pose_in_world.translation() + Eigen::Vector3d(0, 0, object.size_m.z() / 2.0);
  action.place_position_m = place;
  action.pick_object_id = object.name;
  action.held_size_m = object.size_m;
  action.place_target_id = target;
  return action;
}

inline domain::Subtask Subtask(const std::string& id, std::vector<std::string> predecessors = {}) {
  domain::Subtask subtask;
  subtask.id = id;
  subtask.predecessors = std::move(predecessors);
  return subtask;
}

}  // namespace exs2d::coordinator::testing

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_TEST_MOTION_TEST_HELPERS_H_
