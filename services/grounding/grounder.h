// The grounding backend interface (SA-Map, docs/architecture.md §1 step 2): scene description,
// open-vocabulary detection, box-prompted segmentation, and subtask grounding into a pick pose and a place
// pose. Backends live in backends/{classical,model}/ and are chosen by config; the gRPC adapter converts to
// and from the protos.
//
// Workspace: every call names the workspace it projects the observation onto (it comes with each request,
// docs/architecture.md §4: cell config, never a constant). The heightmap grid is
// HeightmapGeometry::Create(workspace, pixel_size_m()). Boxes and masks live on that grid (rows along world
// y, columns along x; cv::Rect x = column, y = row); masks are CV_8UC1, 0 outside and 255 inside, the size of
// the grid.
//
// Frames and units: poses are in the world (cell) frame, meters and radians.
//
// Pose semantics (Ravens pick-and-place, reference/ravens-cliport-tasks.md §1.5-1.6):
//   - pick.position: the suction point on the object's top surface (z = heightmap height there).
//   - place.position: the tool tip (suction point) at release: xy where that same suction point ends, and
//     z = the height of the surface the object will rest on there (Ravens pix_to_xyz of the place pixel)
//     PLUS the picked object's own height (GroundingResult::object_height_m). A planner approaches from
//     above and releases at exactly this pose; the object's bottom then touches the surface.
//   - yaw: tool yaw about world z. The object turns by (place.yaw - pick.yaw) while held; pick.yaw is the
//     object's own yaw estimate modulo its symmetry, so place.yaw is the yaw the object should end at.
//
// Thread-safety: every method is const and safe to call concurrently (workers of one process share one
// backend); backends keep no per-call state.
//
// Deadlines: each call takes an absl::Time deadline and returns DEADLINE_EXCEEDED once it has passed
// (checked between stages; a stage in progress is not interrupted).
//
// Status codes:
//   FAILED_PRECONDITION the request's end effector contradicts the backend's grasp setting (classical: a
//                     suction cell while classical.gripper.enabled forces gripper grasps).
//   INVALID_ARGUMENT  bad observation (see ValidateObservation), bad workspace (field "workspace"), a grid
//                     larger than the backend accepts, empty queries, box off the grid, a subtask
//                     whose pick or target names nothing (no category, colour, label or description).
//   NOT_FOUND         the subtask's object or target is not in the scene; the message says what was searched
//                     for and what was seen. Segment on a box holding no object.
//   DEADLINE_EXCEEDED the deadline passed.
//   UNAVAILABLE       a remote model server is down (model backend with a remote runtime).
//   INTERNAL          a model returned an output that breaks its tensor contract.
#ifndef EXS2D_SERVICES_GROUNDING_GROUNDER_H_
#define EXS2D_SERVICES_GROUNDING_GROUNDER_H_

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"
#include "services/grounding/perception/heightmap_geometry.h"
#include "services/grounding/perception/observation.h"

namespace exs2d::grounding {

// How detections focus the affordances (the paper's ablation): kAdaptive = the segmented object mask,
// kFixed = a fixed-size square around the detection, kNone = the whole view (no mask guidance).
enum class MaskMode { kAdaptive, kFixed, kNone };
absl::string_view MaskModeName(MaskMode mode);                   // "adaptive", "fixed", "none".
absl::StatusOr<MaskMode> ParseMaskMode(absl::string_view name);  // INVALID_ARGUMENT otherwise.

struct Detection {
  std::string query;      // The text query this answers.
  cv::Rect box_px;        // Heightmap pixels.
  double score = 0.0;     // In [0, 1].
  Eigen::Vector2d center_xy_m = Eigen::Vector2d::Zero();  // World xy of the box centre.
  std::string object_id;  // DescribeScene's id for the same observation, when the backend knows it.
};

struct SceneResult {
  domain::SceneDescription scene;  // Objects (world frame) and the text e_t.
  std::vector<cv::Mat> masks;      // One per scene.objects entry, same order.
};

struct ToolPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

// What Segment returns: the mask (grid-sized) and its quality score in [0, 1].
struct SegmentResult {
  cv::Mat mask;
  double score = 0.0;
  std::string object_id;  // DescribeScene's id for the same observation, when the backend knows it.
};

// The tool that will make a grasp (GroundSubtaskRequest.end_effector): the cell's end effector, the same on
// every arm, as the arm gateway reports it (GetCellModel) and the orchestrator passes it on. kUnspecified (a
// client that does not say): the backend's configured default. The classical backend chooses its grasps for
// it (a parallel gripper closes across a letter or kit piece); the model and learned backends pick what
// their models were trained to pick, and the oracle what the sim's demonstrator does in that cell.
enum class EndEffectorKind { kUnspecified, kSuction, kParallelGripper };
struct EndEffector {
  EndEffectorKind kind = EndEffectorKind::kUnspecified;
  // kParallelGripper only, meters, each > 0 (GripperGeometry's meaning): the cell file's values.
  double stroke_m = 0.0;
  double finger_width_m = 0.0;
  double finger_thickness_m = 0.0;
  double grasp_depth_m = 0.0;
};

struct GroundSubtaskRequest {
  Observation observation;
  WorkspaceBounds workspace;
  domain::Subtask subtask;
  std::string instruction;  // The task instruction l_t (context for learned models).
  MaskMode mask_mode = MaskMode::kAdaptive;
  bool refine = true;                    // Run the mask-guided refinement pass.
  bool want_affordance_maps = false;     // Fill GroundingResult's affordance maps.
  int affordance_downsample = 4;         // Max-pool factor for those maps (>= 1).
  EndEffector end_effector;              // The tool the grasp is for.
  absl::Time deadline = absl::InfiniteFuture();
};

struct GroundingResult {
  ToolPose pick;
  ToolPose place;
  double confidence = 0.0;      // In [0, 1].
  std::string pick_object_id;   // DescribeScene ids for the same observation (may be empty).
  std::string place_object_id;
  cv::Mat pick_mask;            // The masks the affordances were focused with.
  cv::Mat place_mask;
  bool refined = false;         // The refinement pass ran and its result was used.
  // The picked object: its own height (top minus what it stands on) and footprint along its own x and y.
  double object_height_m = 0.0;
  double object_size_x_m = 0.0;
  double object_size_y_m = 0.0;
  // Only when requested: CV_32F, max-pooled by affordance_downsample. The place map is the slice of the
  // chosen rotation.
  cv::Mat pick_affordance;
  cv::Mat place_affordance;
};

class Grounder {
 public:
  virtual ~Grounder() = default;

  // Pixel size of the heightmap grid (meters); the grid of a call is HeightmapGeometry::Create(workspace,
  // pixel_size_m()).
  virtual double pixel_size_m() const = 0;
  virtual absl::string_view backend_name() const = 0;

  virtual absl::StatusOr<SceneResult> DescribeScene(const Observation& observation, const WorkspaceBounds& workspace,
                                                    absl::Time deadline) const = 0;
  // One list per call: every detection of every query, best first within a query. A query that matches
  // nothing contributes no detection (not an error).
  virtual absl::StatusOr<std::vector<Detection>> Detect(const Observation& observation,
                                                        const WorkspaceBounds& workspace,
                                                        const std::vector<std::string>& queries,
                                                        absl::Time deadline) const = 0;
  virtual absl::StatusOr<SegmentResult> Segment(const Observation& observation, const WorkspaceBounds& workspace,
                                                const cv::Rect& box_px, absl::Time deadline) const = 0;
  virtual absl::StatusOr<GroundingResult> GroundSubtask(const GroundSubtaskRequest& request) const = 0;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_GROUNDER_H_
