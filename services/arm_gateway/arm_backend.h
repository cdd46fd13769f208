// The interface every robot-cell backend implements (CONVENTIONS: the folder is the API, backends/ hold the
// implementations): `sim` (MuJoCo), `elephant` (Elephant Robotics Pro 630 over TCP), `fake` (instant, for
// other services' tests). One ArmBackend instance drives one world: a hardware cell is one world; the sim
// backend's factory makes many independent worlds.
//
// The gateway's safety layer validates every RoundCommand (joint limits, speed limits, workspace, collisions)
// BEFORE calling ExecuteRound; backends may assume a validated command but must still refuse to move while
// faulted or e-stopped.
//
// Units and frames: SI (radians, seconds, meters); poses in the world (cell) frame. Joint vectors are in the
// arm's joint order (base to tool), as reported by GetArmStates().
//
// Thread-safety: every method may be called from any thread. ExecuteRound runs on the caller's thread and
// blocks until the round ends; EmergencyStop may be called concurrently from another thread and must make a
// running ExecuteRound stop its arms promptly (within one control period) and return.
//
// Status codes: NOT_FOUND for a command (or ResetFault) naming an unknown arm, as in every gateway RPC;
// INVALID_ARGUMENT for malformed points or a duplicate arm; FAILED_PRECONDITION
// when an arm is faulted or e-stopped; UNAVAILABLE when the hardware controller cannot be reached;
// DEADLINE_EXCEEDED when the hardware does not answer in time. No exception crosses this interface.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_ARM_BACKEND_H_
#define EXS2D_SERVICES_ARM_GATEWAY_ARM_BACKEND_H_

#include <Eigen/Geometry>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "common/domain/subtask.h"
#include "common/geometry/camera_intrinsics.h"
#include "common/observation/rgbd_observation.h"
#include "common/robot/piecewise_linear.h"

namespace exs2d::arm_gateway {

enum class GripperStatus { kReleased, kSuctionOn, kHolding };

struct ArmStatus {
  std::string name;
  std::vector<std::string> joint_names;
  Eigen::VectorXd joint_positions_rad;
  Eigen::VectorXd joint_velocities_rad_per_s;  // Empty when the backend cannot measure them.
  Eigen::Isometry3d tool_pose_world = Eigen::Isometry3d::Identity();
  GripperStatus gripper = GripperStatus::kReleased;
  std::string held_object_id;  // Known in simulation only.
  bool moving = false;
  bool faulted = false;
  bool e_stopped = false;
  std::string fault_reason;
};

struct TrajectoryWaypoint {
  double time_s = 0.0;  // On the round's shared clock.
  Eigen::VectorXd positions_rad;
};

struct GripperAction {
  double time_s = 0.0;
  bool suction_on = false;
};

struct ArmMotion {
  std::string arm;
  std::vector<TrajectoryWaypoint> waypoints;  // Strictly increasing times; first = current joints.
  std::vector<GripperAction> gripper_actions;  // In time order.
  std::string subtask_id;
  // Scene object grasped at the first grip-on and carried; empty = unknown.
  std::string pick_object_id;
  // Scene object it is released into or onto; empty = the table, a zone or a relay spot.
  std::string place_object_id;

  // The joints at shared-clock time t, linear between waypoints, held before the first and after the last
  // (robot::LocateKnotSpan); empty without waypoints.
  Eigen::VectorXd PositionAt(double t) const {
    if (waypoints.empty()) return Eigen::VectorXd();
    const robot::KnotSpan span =
        robot::LocateKnotSpan(waypoints.size(), t, [&](std::size_t i) { return waypoints[i].time_s; });
    return robot::JointsAt(span, waypoints[span.before].positions_rad, waypoints[span.after].positions_rad);
  }
};

struct RoundCommand {
  std::vector<ArmMotion> arms;      // Arms not listed hold still.
  double settle_timeout_s = 2.0;    // Simulation: wait this long at most for objects to come to rest.
  // The scene as the planner saw it; empty = the safety layer checks arms, table and static obstacles only.
  std::vector<domain::SceneObject> scene_objects;
};

struct RoundProgress {
  double elapsed_s = 0.0;
  std::vector<ArmStatus> arms;
};

enum class ArmOutcome { kCompleted, kStopped, kFaulted, kIdle };

struct ArmRoundResult {
  std::string arm;
  ArmOutcome outcome = ArmOutcome::kIdle;
  bool holding_object = false;
  std::string held_object_id;
  std::string reason;
  ArmStatus final_state;
};

struct RoundResult {
  std::vector<ArmRoundResult> arms;  // One per arm of the cell.
  double motion_time_s = 0.0;
  double settle_time_s = 0.0;
};

// The camera a frame was taken with: its pinhole and depth range, and where it stood.
struct CameraModel {
  geometry::CameraIntrinsics intrinsics;
  Eigen::Isometry3d pose_world = Eigen::Isometry3d::Identity();  // Optical frame: x right, y down, z forward.
};

// One RGB-D frame: the one in-memory observation type (common/observation/rgbd_observation.h), with the
// intrinsics and pose of the camera that took it.
using CapturedFrame = observation::RgbdObservation;

// Stamps `frame` with the camera that took it.
inline void SetCamera(const CameraModel& camera, CapturedFrame* frame) {
  frame->intrinsics = camera.intrinsics;
  frame->camera_in_world = camera.pose_world;
}

// Called from inside ExecuteRound on its thread, at most every few milliseconds of motion.
using ProgressCallback = std::function<void(const RoundProgress&)>;

class ArmBackend {
 public:
  virtual ~ArmBackend() = default;

  // "sim", "elephant" or "fake".
  virtual absl::string_view backend_name() const = 0;

  // Every arm of the cell, in the cell config's order.
  virtual absl::StatusOr<std::vector<ArmStatus>> GetArmStates() = 0;

  // One RGB-D frame from the cell camera. UNIMPLEMENTED for a backend without a camera.
  virtual absl::StatusOr<CapturedFrame> Capture() = 0;

  // Executes a validated round and blocks until every arm finished, `cancel` became true, or EmergencyStop
  // was called. On cancel the arms stop and the result reports kStopped. `progress` may be empty.
  virtual absl::StatusOr<RoundResult> ExecuteRound(const RoundCommand& command, const std::atomic<bool>& cancel,
                                                   const ProgressCallback& progress) = 0;

  // Stops every arm now and latches the e-stop until ResetFault. Always succeeds at latching; returns the
  // error of a controller that could not be told (the latch holds regardless).
  virtual absl::Status EmergencyStop(absl::string_view reason) = 0;

  // Clears the e-stop latch and faults of one arm ("" = all). FAILED_PRECONDITION when the cause persists.
  virtual absl::Status ResetFault(absl::string_view arm) = 0;
};

// What a simulated episode is: the instruction, the ground-truth plan and its round budget.
struct EpisodeInfo {
  std::string family;
  uint64_t seed = 0;
  bool eval_split = false;
  std::string instruction;
  std::vector<domain::Subtask> ground_truth;
  int max_rounds = 0;
};

struct GoalScore {
  std::string object_id;
  double credit = 0.0;
  double weight = 0.0;
  bool satisfied = false;
  std::string detail;
};

struct EpisodeScore {
  double reward = 0.0;  // In [0, 1], partial credit.
  std::vector<GoalScore> goals;
};

// The scripted demonstrator's closed-loop action for one ground-truth subtask (sim/tasks/oracle.h).
struct OracleActionTruth {
  std::string subtask_id;  // The ground-truth subtask it answers.
  std::string object_id;
  std::string target_object_id;
  Eigen::Vector3d pick_position_m = Eigen::Vector3d::Zero();  // Suction point on the object's top face.
  double pick_yaw_rad = 0.0;
  Eigen::Vector3d place_position_m = Eigen::Vector3d::Zero();  // Tool tip at release.
  double place_yaw_rad = 0.0;
};

// A simulated world's ground truth (GetWorldTruth): the scene now and, when asked, one oracle action.
struct WorldTruth {
  domain::SceneDescription scene;  // The episode's objects at their current poses, the episode's ids.
  bool has_action = false;
  OracleActionTruth action;
};

// A simulated world: an ArmBackend that can be reset to a task family episode and scored.
// Status codes: INVALID_ARGUMENT for an unknown family (the known ones listed); FAILED_PRECONDITION for
// Evaluate or GetTruth before any ResetEpisode; GetTruth: NOT_FOUND when no ground-truth subtask picks the
// given subtask's object (matched by pick/target object ids, else by category, colour and label).
class SimulatedWorld : public ArmBackend {
 public:
  virtual absl::StatusOr<EpisodeInfo> ResetEpisode(const std::string& family, uint64_t seed, bool eval_split) = 0;
  virtual absl::StatusOr<EpisodeScore> Evaluate() = 0;
  // `subtask` may be null (scene only).
  virtual absl::StatusOr<WorldTruth> GetTruth(const domain::Subtask* subtask) = 0;
};

// Makes independent worlds (the sim backend; each with its own physics state, safe to run in parallel).
class WorldFactory {
 public:
  virtual ~WorldFactory() = default;
  virtual absl::StatusOr<std::unique_ptr<ArmBackend>> CreateWorld() = 0;
};

}  // namespace exs2d::arm_gateway

#endif  // EXS2D_SERVICES_ARM_GATEWAY_ARM_BACKEND_H_
