// Fixtures shared by the motion tests: the default cell, scene blocks, pick-and-place actions, subtasks, and a
// round planner fixture with the independent re-check of every trajectory it returns.
// World frame, meters. Test-only (gtest's EXPECT_* report a cell that does not load).
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_TEST_MOTION_TEST_HELPERS_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_TEST_MOTION_TEST_HELPERS_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "absl/strings/str_cat.h"
#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "common/cell/safety_envelope.h"
#include "common/domain/subtask.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/motion/trajectory.h"

namespace exs2d::coordinator::testing {

// A repository file, from the test's EXS2D_SOURCE_DIR (ctest sets it) or the working directory.
inline std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return (root != nullptr ? std::string(root) + "/" : std::string()) + relative;
}

// A cell file of the repository (default deploy/cells/sim_default.yaml) with the given collision padding.
inline std::shared_ptr<const cell::CellModel> LoadCell(
    double padding_m, const std::string& cell_file = "deploy/cells/sim_default.yaml") {
  absl::StatusOr<cell::CellConfig> config = cell::LoadCellConfigFile(SourcePath(cell_file));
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

// A planner on the cell padded by 1 cm, and the independent checks of what it returns on the unpadded cell.
class RoundPlannerFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    planning_cell_ = LoadCell(0.01);
    verifying_cell_ = LoadCell(0.0);
    RoundPlannerOptions options;
    options.joint.timeout_s = 5.0;  // Generous: tests assert results, not speed.
    absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(planning_cell_, options);
    ASSERT_TRUE(planner.ok()) << planner.status();
    planner_ = *std::move(planner);
  }

  std::vector<ArmJointState> ParkedArms() const {
    std::vector<ArmJointState> arms;
    for (size_t k = 0; k < planning_cell_->arms().size(); ++k) {
      arms.push_back({planning_cell_->arms()[k].name, planner_->park_joints(static_cast<int>(k)), true});
    }
    return arms;
  }

  // The independent check: limits, speed, the safety envelope, and collisions densely with the held objects the
  // events imply. `request.actions` must hold the actions as executed (relay legs substituted).
  void ExpectSafe(const DualArmTrajectory& trajectory, const RoundRequest& request) {
    ASSERT_FALSE(trajectory.positions.empty());
    ASSERT_EQ(trajectory.times_s.size(), trajectory.positions.size());
    EXPECT_EQ(trajectory.times_s.front(), 0.0);
    Eigen::VectorXd lower(12), upper(12), speed(12);
    for (int k = 0; k < 2; ++k) {
      lower.segment(6 * k, 6) = verifying_cell_->arms()[k].robot->lower_limits();
      upper.segment(6 * k, 6) = verifying_cell_->arms()[k].robot->upper_limits();
      speed.segment(6 * k, 6) = verifying_cell_->arms()[k].robot->max_velocities();
    }
    for (size_t i = 0; i < trajectory.positions.size(); ++i) {
      const Eigen::VectorXd& q = trajectory.positions[i];
      ASSERT_EQ(q.size(), 12);
      ExpectInsideEnvelope(q, absl::StrCat("waypoint ", i));
      EXPECT_TRUE((q.array() >= lower.array() - 1e-9).all() && (q.array() <= upper.array() + 1e-9).all())
          << i;
      if (i > 0) {
        const double dt = trajectory.times_s[i] - trajectory.times_s[i - 1];
        ASSERT_GT(dt, 0.0);
        const Eigen::VectorXd velocity = (q - trajectory.positions[i - 1]).cwiseAbs() / dt;
        EXPECT_TRUE((velocity.array() <= speed.array() * (1 + 1e-6)).all())
            << "speed limit at waypoint " << i;
      }
    }
    // Collision world: scene minus the picked objects and the place targets (the tool touches those).
    std::map<std::string, const PickPlaceAction*> action_of;
    for (const PickPlaceAction& action : request.actions) action_of[action.subtask_id] = &action;
    std::vector<robot::BoxObstacle> boxes;
    for (const robot::BoxObstacle& box : request.scene_boxes) {
      bool touched = false;
      for (const PickPlaceAction& action : request.actions) {
        touched = touched || box.name == action.pick_object_id || box.name == action.place_target_id;
      }
      if (!touched) boxes.push_back(box);
    }
    std::vector<double> cuts = {0.0};
    for (const GripperEvent& event : trajectory.events) cuts.push_back(event.time_s);
    cuts.push_back(trajectory.duration_s());
    // Held objects: full boxes, except within support_clearance_m of their grasp or release (the object rests
    // on its support there), where their bottom slice is left out as the planner does.
    const double clearance = planner_->options().support_clearance_m;
    for (size_t c = 1; c < cuts.size(); ++c) {
      std::map<std::string, robot::HeldObject> held;
      std::map<std::string, robot::HeldObject> resting;
      std::map<std::string, const PickPlaceAction*> held_action;
      for (const GripperEvent& event : trajectory.events) {
        if (event.time_s > cuts[c - 1] + 1e-12) break;
        const PickPlaceAction& action = *action_of.at(event.subtask_id);
        if (event.action == GripperAction::kGrasp) {
          held[event.arm] = robot::HeldObject::BelowTool(action.held_size_m, 0.0, action.pick_object_id);
          resting[event.arm] = robot::HeldObject::BelowTool(
              action.held_size_m - Eigen::Vector3d(0, 0, std::min(clearance, action.held_size_m.z() / 2)), 0.0,
              action.pick_object_id);
          held_action[event.arm] = &action;
        } else {
          held.erase(event.arm);
          resting.erase(event.arm);
          held_action.erase(event.arm);
        }
      }
      absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
          verifying_cell_->MakeCollisionChecker(boxes, held);
      ASSERT_TRUE(checker.ok()) << checker.status();
      absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> resting_checker =
          verifying_cell_->MakeCollisionChecker(boxes, resting);
      ASSERT_TRUE(resting_checker.ok()) << resting_checker.status();
      auto at_rest = [&](double t) {
        for (const auto& [arm, action] : held_action) {
          const Eigen::Vector3d tool = ToolAt(trajectory, arm, t);
          for (const Eigen::Vector3d& end : {action->pick_position_m, action->place_position_m}) {
            if ((tool.head<2>() - end.head<2>()).norm() < 2e-3 && std::abs(tool.z() - end.z()) < clearance + 1e-4)
              return true;
          }
        }
        return false;
      };
      // Sample [cuts[c-1], cuts[c]] so that no joint moves more than 0.002 rad between samples.
      double t = cuts[c - 1];
      Eigen::VectorXd q = trajectory.PositionAt(t);
      while (t < cuts[c]) {
        const auto it = std::upper_bound(trajectory.times_s.begin(), trajectory.times_s.end(), t);
        const size_t i = std::min<size_t>(static_cast<size_t>(it - trajectory.times_s.begin()),
                                          trajectory.times_s.size() - 1);
        const double span = trajectory.times_s[i] - trajectory.times_s[i - 1];
        const double rate =
            span > 0 ? (trajectory.positions[i] - trajectory.positions[i - 1]).cwiseAbs().maxCoeff() / span
                     : 0;
        const double dt = rate > 0 ? 0.002 / rate : span;
        t = std::min(cuts[c], t + std::max(dt, 1e-6));
        q = trajectory.PositionAt(t);
        ExpectInsideEnvelope(q, absl::StrCat("t = ", t));
        absl::StatusOr<robot::CollisionReport> report = (at_rest(t) ? *resting_checker : *checker)->Check(q, false);
        ASSERT_TRUE(report.ok());
        ASSERT_FALSE(report->in_collision()) << "collision at t = " << t << ": " << report->contacts[0].body_a
                                             << " - " << report->contacts[0].body_b;
      }
    }
  }

  // The arm gateway's test (common/cell/safety_envelope.h), independent of the planner's checker.
  void ExpectInsideEnvelope(const Eigen::VectorXd& q, const std::string& where) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d tip = verifying_cell_->arms()[k].ToolPoseInWorld(q.segment(6 * k, 6)).translation();
      ASSERT_TRUE(cell::ToolTipInsideEnvelope(verifying_cell_->config(), tip))
          << verifying_cell_->arms()[k].name << " at " << where << ": "
          << cell::DescribeEnvelopeViolation(verifying_cell_->config(), tip);
    }
  }

  Eigen::Vector3d ToolAt(const DualArmTrajectory& trajectory, const std::string& arm, double t) const {
    const int k = arm == "left" ? 0 : 1;
    return verifying_cell_->arms()[k]
        .ToolPoseInWorld(trajectory.PositionAt(t).segment(6 * k, 6))
        .translation();
  }

  static const GripperEvent* Event(const DualArmTrajectory& trajectory, const std::string& subtask,
                                   GripperAction action) {
    for (const GripperEvent& event : trajectory.events) {
      if (event.subtask_id == subtask && event.action == action) return &event;
    }
    return nullptr;
  }

  std::shared_ptr<const cell::CellModel> planning_cell_;
  std::shared_ptr<const cell::CellModel> verifying_cell_;
  std::unique_ptr<RoundPlanner> planner_;
};

}  // namespace exs2d::coordinator::testing

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_TEST_MOTION_TEST_HELPERS_H_
