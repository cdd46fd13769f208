// Test and bench helper: one simulated cell (the arm gateway's MuJoCo world, built from the cell YAML exactly
// as the gateway's sim backend builds it) reset to a task-family episode, rendered by the cell camera (the
// capture the gateway serves), and turned into a grounding Observation. Objects can be teleported between
// captures so a bench can step through a subtask DAG without running the arms.
//
// Ground truth (object poses, the episode's targets) is exposed for scorers only; the grounder under test
// receives nothing but the Observation and the workspace.
//
// Frames and units: world (cell) frame of docs/architecture.md §4, SI. Object poses are the episode's object frames
// (footprint centre at the object's bottom).
// Thread-safety: not thread-safe; use one SimScene per thread (the worlds are independent).
// Errors: Create: the cell config's (NOT_FOUND for a missing file, INVALID_ARGUMENT for a bad value);
// Reset: NOT_FOUND for an unknown family, the family's generation errors; MoveObject: NOT_FOUND for an
// unknown id; Capture: INTERNAL when rendering fails.
#ifndef EXS2D_SERVICES_GROUNDING_TEST_SIM_SCENE_H_
#define EXS2D_SERVICES_GROUNDING_TEST_SIM_SCENE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/domain/scene.h"
#include "services/arm_gateway/backends/sim/sim_types.h"
#include "services/arm_gateway/backends/sim/sim_world.h"
#include "sim/tasks/episode.h"
#include "services/grounding/perception/observation.h"

namespace exs2d::grounding::testing {

struct SimSceneOptions {
  // Relative paths are resolved against $EXS2D_SOURCE_DIR (set by ctest) or the current directory.
  std::string cell_path = "deploy/cells/sim_default.yaml";
  double color_noise_stddev = 0.0;    // The gateway's sim.camera_noise_color (default 0).
  double depth_noise_stddev_m = 0.0;  // The gateway's sim.camera_noise_depth_m (default 0).
};

class SimScene final {
 public:
  static absl::StatusOr<std::unique_ptr<SimScene>> Create(const SimSceneOptions& options = {});

  // Generates the family's episode for (seed, split) in the cell workspace and resets the world to it.
  absl::StatusOr<sim::tasks::Episode> Reset(absl::string_view family, std::uint64_t seed,
                                                    sim::tasks::Split split);
  // Teleports an object (its frame: footprint centre at its bottom) and rebuilds the world with every other
  // object where physics left it; physics is not stepped, so the next Capture shows the object exactly there.
  absl::Status MoveObject(const std::string& id, const domain::Se2Pose& pose, double z_m);
  // Executes a grounding answer for real: a top-down suction pick-and-place round (approach from above,
  // suction at pick_tip with the tool at pick_yaw, release at place_tip with the tool at place_yaw, back to
  // the park pose) by the arm nearer to the two points (the other one when IK fails), then lets physics
  // settle, so the next Capture shows what the real cell would (offsets, tilts, drops). INVALID_ARGUMENT /
  // NOT_FOUND when neither arm can reach; the world is unchanged then.
  absl::Status ExecutePickPlace(const Eigen::Vector3d& pick_tip, double pick_yaw_rad,
                                const Eigen::Vector3d& place_tip, double place_yaw_rad);
  // The cell camera's RGB-D frame as grounding receives it.
  absl::StatusOr<Observation> Capture();

  // The cell workspace as grounding requests carry it (z from 0 to the cell's z_max).
  const WorkspaceBounds& workspace() const { return workspace_; }
  // Ground truth, for scorers only: the current object poses, keyed by id.
  sim::tasks::ObjectPoseMap Poses() const;

 private:
  SimScene(std::unique_ptr<arm_gateway::sim::SimWorld> world, arm_gateway::sim::SimWorldConfig config,
           WorkspaceBounds workspace)
      : world_(std::move(world)), config_(std::move(config)), workspace_(workspace) {}

  std::unique_ptr<arm_gateway::sim::SimWorld> world_;
  arm_gateway::sim::SimWorldConfig config_;
  WorkspaceBounds workspace_;
  std::vector<arm_gateway::sim::SimObjectSpec> objects_;
  std::uint64_t seed_ = 0;
};

}  // namespace exs2d::grounding::testing

#endif  // EXS2D_SERVICES_GROUNDING_TEST_SIM_SCENE_H_
