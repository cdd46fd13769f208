// The classical grounding backend (embedded default): colour and geometry on the heightmap, no learned
// model. DescribeScene parses the heightmap (SceneParser); Detect matches text queries against the parsed
// objects; Segment returns the mask of the object a box covers best; GroundSubtask picks at the most interior
// point of the object's mask (distance transform) at its top height and places in the zone where the
// object's whole footprint fits (a block nearest the centre, a letter nearest a free quadrant centre),
// the top of the target stack, the bowl centre, or the kit hole's pose with the piece's yaw matched to it
// (modulo symmetry), then refines both on crops (the paper's mask-guided refinement).
//
// Two-arm objects (issue 16): a tray is picked at the handle its subtask names ("left handle": the larger
// world y), and a cloth laid onto itself (family fold-cloth: "fold the near left corner of the orange cloth
// onto its far left corner") is picked at the corner the text names before "onto" and released one cloth
// height above the one it names after, both ClassicalConfig::cloth_corner_inset_m inside the cloth's
// rectangle; near is the arms' side (the smaller world x), left the larger world y. A fold's text without
// "onto", or a part of it naming no near/far left/right corner, is INVALID_ARGUMENT naming subtask.text and
// the words. The fold's place object is the cloth itself.
//
// Gripper grasps are for a parallel-gripper cell: the request's end effector says so (the orchestrator passes
// the one the arm gateway reports for its cell), or, for a request that names none, the configured default
// (ClassicalConfig::gripper_grasps). Then a letter or a kit piece is picked across the closing line
// GripperGraspPlanner chooses from its mask: the pick pose is the tool centre between the two contacts at the
// grasp's yaw (tool x = the closing direction), the place pose moves that same point with the object, and the
// candidates are tried best first until both open fingers clear the neighbours at the place too (in a zone,
// the spot is chosen so that they do). The picked object's size is then given in the grasp's frame:
// object_size_x_m the width between the contacts, object_size_y_m its extent across (at least x), so a
// planner that closes across the narrow side takes this grasp.
//
// Parsed scenes are cached per observation and workspace (SceneCache): DescribeScene followed by
// GroundSubtask calls on the same observation parse it once, also when the calls arrive together (the later
// ones wait for the parse in progress).
//
// The gripper's geometry is the request's (the cell file's stroke, finger width and thickness, grasp depth);
// the clearance and contact margin are this service's (classical.gripper.*). A suction request while
// gripper grasps are forced on (classical.gripper.enabled) is FAILED_PRECONDITION naming that setting; a
// request's gripper geometry out of range is INVALID_ARGUMENT naming end_effector.<field>.
//
// Frames, pose semantics, thread-safety, deadlines and status codes: see grounder.h.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_CLASSICAL_GROUNDER_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_CLASSICAL_GROUNDER_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/grounding/backends/classical/classical_config.h"
#include "services/grounding/backends/classical/gripper_grasp.h"
#include "services/grounding/backends/classical/scene_cache.h"
#include "services/grounding/backends/classical/scene_parser.h"
#include "services/grounding/grounder.h"

namespace exs2d::grounding {

class ClassicalGrounder final : public Grounder {
 public:
  // INVALID_ARGUMENT for a bad config (pixel size, palette, shapes).
  static absl::StatusOr<std::unique_ptr<ClassicalGrounder>> Create(const ClassicalConfig& config = {});

  double pixel_size_m() const override { return parser_->config().pixel_size_m; }
  absl::string_view backend_name() const override { return "classical"; }

  absl::StatusOr<SceneResult> DescribeScene(const Observation& observation, const WorkspaceBounds& workspace,
                                            absl::Time deadline) const override;
  absl::StatusOr<std::vector<Detection>> Detect(const Observation& observation, const WorkspaceBounds& workspace,
                                                const std::vector<std::string>& queries,
                                                absl::Time deadline) const override;
  absl::StatusOr<SegmentResult> Segment(const Observation& observation, const WorkspaceBounds& workspace,
                                        const cv::Rect& box_px, absl::Time deadline) const override;
  absl::StatusOr<GroundingResult> GroundSubtask(const GroundSubtaskRequest& request) const override;

  const SceneParser& parser() const { return *parser_; }
  // The grid of `workspace`: INVALID_ARGUMENT naming "workspace" for bad bounds or a grid over
  // max_grid_pixels.
  absl::StatusOr<HeightmapGeometry> GridFor(const WorkspaceBounds& workspace) const;
  // The parsed scene of an observation (from the cache when it was parsed before).
  absl::StatusOr<std::shared_ptr<const ParsedScene>> ParseScene(const Observation& observation,
                                                                const WorkspaceBounds& workspace) const;
  const SceneCache& cache() const { return *cache_; }

 private:
  ClassicalGrounder(std::unique_ptr<SceneParser> parser, std::optional<GripperGraspPlanner> gripper);

  std::unique_ptr<SceneParser> parser_;
  std::unique_ptr<SceneCache> cache_;
  std::vector<std::string> colors_;
  std::vector<std::string> labels_;
  // The gripper a request's grasps are for: its end effector's, else gripper_ (see the file comment).
  absl::StatusOr<std::optional<GripperGraspPlanner>> GripperFor(const EndEffector& end_effector) const;

  std::optional<GripperGraspPlanner> gripper_;  // Set with gripper grasps on by default (config).
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_CLASSICAL_GROUNDER_H_
