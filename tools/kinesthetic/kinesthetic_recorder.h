// Records kinesthetic demonstrations on the real cell (issue 15 point 4 of the issue, "demonstrations"): one Pro 630
// arm in free-drive (`set_free_move(1)`), a person guides it, and at each key press the recorder takes
//   - MarkPick: the camera frame (the step's observation) and the tool pose (the pick), then
//   - MarkPlace: the tool pose (the place),
// and writes the step to the learned-agent dataset (common/demos, DemoWriter; source "kinesthetic"). The tool
// pose is the arm's forward kinematics of `get_angles()` (the cell's RobotModel), in the world frame; the yaw is
// the tool x axis's angle about world z.
//
// Units and frames: SI, world (cell) frame.
// Thread-safety: not thread-safe (one operator, one thread).
// Status codes: FAILED_PRECONDITION for calls out of order (MarkPlace before MarkPick, marks outside an
// episode); the controller's errors (UNAVAILABLE, DEADLINE_EXCEEDED, FAILED_PRECONDITION) and the camera's
// (UNAVAILABLE naming the device) pass through, as do DemoWriter's (INVALID_ARGUMENT naming the field).
// EndEpisode and Finish turn free-drive off whatever happened before.
#ifndef EXS2D_TOOLS_KINESTHETIC_KINESTHETIC_RECORDER_H_
#define EXS2D_TOOLS_KINESTHETIC_KINESTHETIC_RECORDER_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/demos/demo_writer.h"
#include "services/arm_gateway/backends/elephant/pro630_client.h"
#include "services/arm_gateway/camera/camera.h"

namespace exs2d::kinesthetic {

struct KinestheticRecorderOptions {
  std::string cell_id;
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  // Tool pose in the arm base for joint angles (rad): the cell's RobotModel::ToolPose.
  std::function<Eigen::Isometry3d(const Eigen::VectorXd&)> tool_pose_in_base;
  demos::WorkspaceBounds workspace;
};

class KinestheticRecorder final {
 public:
  // Borrows the controller, camera and writer (they must outlive the recorder).
  static absl::StatusOr<std::unique_ptr<KinestheticRecorder>> Create(const KinestheticRecorderOptions& options,
                                                                     arm_gateway::elephant::Pro630Client* controller,
                                                                     arm_gateway::camera::Camera* camera,
                                                                     demos::DemoWriter* writer);

  // Starts an episode and puts the arm in free-drive.
  absl::Status BeginEpisode(const std::string& id, const std::string& family, const std::string& instruction);
  // Camera frame + tool pose as the pick of the next step.
  absl::Status MarkPick(const domain::ObjectRef& object, const std::string& subtask_text);
  // Tool pose as the place; writes the step.
  absl::Status MarkPlace(const domain::ObjectRef& target);
  // Ends the episode (a pending pick without its place is dropped) and turns free-drive off.
  absl::Status EndEpisode();

  int steps_in_episode() const { return step_index_; }
  // The tool pose now (world), for the operator's display.
  absl::StatusOr<Eigen::Isometry3d> ToolPose();

 private:
  KinestheticRecorder(KinestheticRecorderOptions options, arm_gateway::elephant::Pro630Client* controller,
                      arm_gateway::camera::Camera* camera, demos::DemoWriter* writer)
      : options_(std::move(options)), controller_(controller), camera_(camera), writer_(writer) {}

  const KinestheticRecorderOptions options_;
  arm_gateway::elephant::Pro630Client* const controller_;
  arm_gateway::camera::Camera* const camera_;
  demos::DemoWriter* const writer_;
  bool in_episode_ = false;
  bool header_written_ = false;
  std::string episode_id_, family_, instruction_;
  int step_index_ = 0;
  std::optional<demos::DemoStep> pending_;
};

}  // namespace exs2d::kinesthetic

#endif  // EXS2D_TOOLS_KINESTHETIC_KINESTHETIC_RECORDER_H_
