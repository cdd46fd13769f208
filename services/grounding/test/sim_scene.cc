#include "services/grounding/test/sim_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "common/cell/cell_config.h"
#include "common/cell/workspace_bounds_of.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/backends/sim/frame_observation.h"
#include "services/arm_gateway/backends/sim/sim_cell_config.h"
#include "services/arm_gateway/backends/sim/sim_task_episode.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"

namespace exs2d::grounding::testing {
namespace {

namespace sim = ::exs2d::arm_gateway::sim;
namespace tasks = ::exs2d::sim::tasks;

std::string ResolvePath(const std::string& path) {
  if (!path.empty() && path.front() == '/') return path;
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return root != nullptr ? absl::StrCat(root, "/", path) : path;
}

}  // namespace

absl::StatusOr<std::unique_ptr<SimScene>> SimScene::Create(const SimSceneOptions& options) {
  ASSIGN_OR_RETURN(cell::CellConfig cell, cell::LoadCellConfigFile(ResolvePath(options.cell_path)));
  sim::SimCellOptions sim_options;
  sim_options.color_noise_stddev = options.color_noise_stddev;
  sim_options.depth_noise_stddev_m = options.depth_noise_stddev_m;
  ASSIGN_OR_RETURN(sim::SimWorldConfig config, sim::SimWorldConfigFromCell(cell, sim_options));
  ASSIGN_OR_RETURN(std::unique_ptr<sim::SimWorld> world, sim::SimWorld::Create(config));
  sim::SimWorldConfig kept = config;
  return std::unique_ptr<SimScene>(
      new SimScene(std::move(world), std::move(kept), cell::BoundsOf(cell.workspace)));
}

absl::StatusOr<tasks::Episode> SimScene::Reset(absl::string_view family, std::uint64_t seed, tasks::Split split) {
  ASSIGN_OR_RETURN(tasks::Episode episode, sim::ResetWorldToTask(*world_, family, seed, split, workspace_));
  ASSIGN_OR_RETURN(objects_, sim::SimObjectsFromEpisode(episode));
  seed_ = seed;
  return episode;
}

absl::Status SimScene::MoveObject(const std::string& id, const domain::Se2Pose& pose, double z_m) {
  // Rebuilding resets every object to its spec: carry over where physics left them.
  for (const sim::ObjectState& state : world_->ObjectStates()) {
    for (sim::SimObjectSpec& spec : objects_) {
      if (spec.id == state.id && spec.movable) spec.pose = state.pose;
    }
  }
  for (sim::SimObjectSpec& spec : objects_) {
    if (spec.id != id) continue;
    spec.pose.position_m = Eigen::Vector3d(pose.x_m, pose.y_m, z_m);
    spec.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(pose.yaw_rad, Eigen::Vector3d::UnitZ()));
    return world_->Reset(objects_, seed_);
  }
  return absl::NotFoundError(absl::StrCat("MoveObject: no object \"", id, "\" in the scene"));
}

absl::Status SimScene::ExecutePickPlace(const Eigen::Vector3d& pick_tip, double pick_yaw_rad,
                                        const Eigen::Vector3d& place_tip, double place_yaw_rad) {
  const double mid_y = 0.5 * (pick_tip.y() + place_tip.y());
  std::vector<const sim::SimArmSpec*> arms;
  for (const sim::SimArmSpec& arm : config_.arms) arms.push_back(&arm);
  std::sort(arms.begin(), arms.end(), [mid_y](const sim::SimArmSpec* a, const sim::SimArmSpec* b) {
    return std::abs(a->base_pose.position_m.y() - mid_y) < std::abs(b->base_pose.position_m.y() - mid_y);
  });
  absl::Status last = absl::NotFoundError("ExecutePickPlace: the cell has no arm");
  for (const sim::SimArmSpec* arm : arms) {
    ASSIGN_OR_RETURN(sim::ArmState state, world_->GetArmState(arm->name));
    sim::testing::PickPlaceOptions options;
    options.pick_yaw_rad = pick_yaw_rad;
    options.place_yaw_rad = place_yaw_rad;
    options.return_to_start = true;
    options.segment_s = 0.5;  // Brisk but well inside the joint speed limits; halves the simulated time.
    auto plan = sim::testing::MakePickPlace(config_, arm->name, state.positions_rad, pick_tip, place_tip, options);
    if (!plan.ok()) {
      last = plan.status();
      continue;
    }
    sim::RoundCommand round;
    round.trajectories.push_back(plan->trajectory);
    round.suction_events = plan->suction;
    ASSIGN_OR_RETURN(sim::RoundResult result, world_->ExecuteRound(round));
    (void)result;
    return absl::OkStatus();
  }
  return last;
}

absl::StatusOr<Observation> SimScene::Capture() {
  ASSIGN_OR_RETURN(sim::RgbdFrame frame, world_->Capture());
  return sim::ObservationOf(frame);
}

tasks::ObjectPoseMap SimScene::Poses() const { return sim::ObjectPoseMapOf(world_->ObjectStates()); }

}  // namespace exs2d::grounding::testing
