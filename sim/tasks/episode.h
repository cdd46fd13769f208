// Plain data of one generated benchmark episode (docs/architecture.md §5): the objects a simulator instantiates, the
// instruction, the ground-truth subtask DAG with its place targets, and the goals the reward is computed
// from. No MuJoCo and no protobuf here: the sim backend reads these structs to build its world, the lead's
// gRPC adapters convert them at the edge.
//
// Frames and units: world (cell) frame of docs/architecture.md §4, origin on the table surface, z up; meters, radians,
// kilograms. Every object has its own frame whose origin is the centre of its footprint at the object's
// BOTTOM (z = 0 in the object frame is the face resting on the support), x/y in the table plane. Geometry
// boxes are expressed in that frame. A pose's z is therefore the height of the object's bottom.
//
// Thread-safety: plain values; const access from several threads is safe.
#ifndef EXS2D_SIM_TASKS_EPISODE_H_
#define EXS2D_SIM_TASKS_EPISODE_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"
#include "common/geometry/workspace_bounds.h"

namespace exs2d::sim::tasks {

// CLIPort-style split: training scenes draw colours, letters and kit shapes from the training sets,
// evaluation scenes from the evaluation sets.
enum class Split { kTrain = 0, kEval };

// "train" / "eval".
absl::string_view SplitName(Split split);
// Inverse of SplitName (also accepts "test" and "val" as eval, as CLIPort does); INVALID_ARGUMENT otherwise.
absl::StatusOr<Split> ParseSplit(absl::string_view name);

// The cell's workspace (world frame), the one workspace type (common/geometry/workspace_bounds.h; a cell file
// gives it through cell::BoundsOf): every object of an episode lies in its x-y rectangle entirely.
using Workspace = geometry::WorkspaceBounds;

// The workspace of the default cell, deploy/cells/sim_default.yaml (sim_cell_config_test keeps them equal):
// what an episode generated without a cell lies in.
inline constexpr Workspace kDefaultCellWorkspace{0.14, 0.49, -0.45, 0.45, 0.0, 0.28};

// INVALID_ARGUMENT naming the field when an x or y bound is not finite or the rectangle is empty.
absl::Status ValidateWorkspace(const Workspace& workspace);

// 8-bit sRGB colour.
struct Rgb {
  int r = 0;
  int g = 0;
  int b = 0;
};

// One convex piece of an object's geometry: a box in the object frame, rotated by yaw_rad about the object's
// z axis. Visual-only boxes (collides == false) are markings the simulator renders but does not collide with.
struct GeometryBox {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  bool collides = true;
};

struct TaskObject {
  std::string id;  // Unique within the episode, e.g. "block_red_0".
  domain::ObjectCategory category = domain::ObjectCategory::kUnknown;
  std::string color;  // Palette name ("red"); empty for uncoloured objects.
  Rgb rgb;
  std::string label;        // Letter ("E") or kit shape ("plus"); empty otherwise.
  std::string description;  // Words naming it uniquely in the scene: "red block", "left E hole".
  bool movable = true;      // false: fixed to the world (bowls, zones, kit, kit holes).
  domain::Se2Pose pose;     // Initial pose of the object frame (footprint centre, yaw) in the world.
  double z_m = 0.0;         // Initial height of the object's bottom (0 on the table).
  double mass_kg = 0.0;
  double friction = 1.0;  // Sliding friction coefficient.
  std::vector<GeometryBox> boxes;
  double height_m = 0.0;  // Top of the geometry above the object's bottom.
  // Rotational symmetry period about z used by yaw checks: 2*pi for none, pi/2 for a square; 0 means any
  // yaw is equivalent (bowls, zones).
  double yaw_symmetry_rad = 0.0;
  // Where a suction cup should grasp, in the object frame (xy; the grasp is on the top face at height_m).
  // The footprint centre for solid objects; the stroke point nearest the centroid for letters and pieces
  // (their centre may be empty space, e.g. an O).
  Eigen::Vector2d grasp_point_m = Eigen::Vector2d::Zero();
  // Id of the object this one rests on ("kit" for kit holes); empty when it stands on the table.
  std::string support_id;
  // The suction cup holds the grip point but no torque (a ball joint at the cup): long objects such as a
  // tray held by one handle hang from the cup instead of being cantilevered by it.
  bool suction_pivots = false;
  // A cloth (family h, fold-cloth) when cloth_count > 0: a square grid of cloth_count x cloth_count nodes
  // (spheres of cloth_node_radius_m), cloth_spacing_m apart, flat in the object frame's xy plane; node
  // centres at height cloth_node_radius_m. `boxes` hold its flat footprint (one box) for layout and scene
  // text. Its corners: ClothCornerOffset / ClothCornerId below.
  int cloth_count = 0;
  double cloth_spacing_m = 0.0;
  double cloth_node_radius_m = 0.0;
};

// A cloth's four corner nodes: 0 at (-h, -h) in its frame, 1 at (-h, +h), 2 at (+h, -h), 3 at (+h, +h), with
// h = (cloth_count - 1) / 2 * cloth_spacing_m, at the node centres' height (the simulator's order too).
inline constexpr int kClothCorners = 4;
Eigen::Vector3d ClothCornerOffset(const TaskObject& cloth, int corner);
// The pose-map id under which a simulator reports a cloth corner node's position: "<cloth id>#corner<k>".
std::string ClothCornerId(absl::string_view cloth_id, int corner);

// Ravens-style goal. kStack: blocks in object_ids stacked inside the zone target_ids[0], one per level of
// level_height_m, z within z_tolerance_m, any order, credit only for a contiguous stack from the bottom.
// kPose: each object must lie within pos_tolerance_m (xy) of one of its allowed targets and, when
// yaw_tolerance_rad > 0, within that yaw modulo the object's yaw_symmetry_rad; one object per target.
// kZone: objects in object_ids must lie inside the zone target_ids[0] (credit = fraction of their sample
// points inside), objects in excluded_object_ids must stay out (the fraction inside is subtracted).
// kCover (g): set i is roll object_ids[i], bowl target_ids[i] and lid cover_ids[i]. The roll is in when its
// xy lies within pos_tolerance_m of the bowl's centre and its bottom below the bowl's rim (rim_height_m);
// the lid is on when its xy lies within cover_pos_tolerance_m of the bowl's centre, its bottom within
// z_tolerance_m of rim_height_m (resting on the walls) and it tilts by at most tilt_tolerance_rad. Order
// shows in the final state: a set earns weight/N with the roll in and the lid on, weight/(2N) with the roll
// in and no lid, and 0 with the lid on an empty bowl (covered first) or the roll out.
// kCarry (h): the carried object object_ids[0] (a tray) must rest on target_ids[0] (a stand) with the
// payloads carried_ids still in its middle. Each end point end_points_m[i] (tray frame, xy at the tray's
// bottom) earns half when it lies within pos_tolerance_m (xy) of a distinct stand point end_points_m[j]
// (stand frame, on its top at rim_height_m) and within z_tolerance_m of that height. The ends' sum is halved
// unless every payload lies in the tray's middle: xy within zone_half_x_m, zone_half_y_m of its centre (tray
// frame) and its bottom within z_tolerance_m of the plate top (level_height_m above the tray's bottom).
// kFold (h): the cloth object_ids[0] is folded when each corner pair (fold_pairs[i].first onto
// fold_pairs[i].second, ClothCornerOffset numbering) ends within pos_tolerance_m (3D, between the corner
// nodes' centres, ClothCornerPosition). A pair earns weight / N x clamp((D - d) / (D - pos_tolerance_m), 0,
// 1) at distance d, D being the pair's distance on the flat cloth: an unfolded cloth earns 0, a fold short
// of the corner part of the credit.
enum class GoalMetric { kStack = 0, kPose, kZone, kCover, kCarry, kFold };

absl::string_view GoalMetricName(GoalMetric metric);

struct Goal {
  std::string id;  // "g1".
  GoalMetric metric = GoalMetric::kPose;
  std::vector<std::string> object_ids;
  std::vector<std::string> target_ids;
  // kPose only: allowed_targets[i] lists the target ids object_ids[i] may occupy (a subset of target_ids).
  std::vector<std::vector<std::string>> allowed_targets;
  std::vector<std::string> excluded_object_ids;  // kZone only.
  double weight = 1.0;                           // Share of the episode reward; the goals' weights sum to 1.
  double pos_tolerance_m = 0.0;                  // kPose.
  double yaw_tolerance_rad = 0.0;                // kPose; 0 ignores yaw.
  double level_height_m = 0.0;                   // kStack.
  double z_tolerance_m = 0.0;                    // kStack.
  double zone_half_x_m = 0.0;                    // kStack, kZone: scoring half extents in the zone frame.
  double zone_half_y_m = 0.0;
  std::vector<std::string> cover_ids;    // kCover: the lid of each set, parallel to object_ids.
  double cover_pos_tolerance_m = 0.0;    // kCover.
  double rim_height_m = 0.0;             // kCover.
  double tilt_tolerance_rad = 0.0;       // kCover.
  std::vector<std::string> carried_ids;  // kCarry: payloads that must stay on the carried object.
  std::vector<Eigen::Vector2d>
      end_points_m;  // kCarry: the carried object's ends, in its frame and the stand's.
  std::vector<std::pair<int, int>> fold_pairs;  // kFold: (corner, the corner it goes onto).
};

// Ground-truth placement of one subtask: where the picked object's frame ends when the subtask is done.
struct PlaceTarget {
  std::string subtask_id;
  std::string object_id;         // The object picked.
  std::string target_object_id;  // Zone, bowl, kit hole or block it goes to.
  domain::Se2Pose pose;  // Object frame target in the world, assuming every earlier subtask was perfect.
  double z_m = 0.0;      // Height of the object's bottom at the target.
  // Non-empty for stacking: the object goes on top of this object wherever it actually is.
  std::string stack_on_object_id;
  bool yaw_free = false;  // The reward ignores yaw: keep the object's current yaw.
  // Where this subtask grasps the object (object frame xy, on its top face), when it is not the object's
  // own grasp_point_m: each end of a tray carried by two arms at once.
  bool has_grasp_point = false;
  Eigen::Vector2d grasp_point_m = Eigen::Vector2d::Zero();
  // A cloth fold (fold-cloth): the subtask grasps corner fold_corner and lays it onto corner fold_onto_corner
  // (ClothCornerOffset numbering), wherever those corners are; -1 otherwise. pose / z_m then hold the cloth
  // moved rigidly by the corner's displacement, a bookkeeping pose only.
  int fold_corner = -1;
  int fold_onto_corner = -1;
};

struct Episode {
  std::string family;  // Registry name, e.g. "blocks-in-bowls".
  uint64_t seed = 0;
  Split split = Split::kTrain;
  Workspace workspace;
  std::string instruction;
  int instruction_template = 0;  // Index of the phrasing used, for coverage statistics.
  std::vector<TaskObject> objects;
  std::vector<domain::Subtask> subtasks;  // Ground-truth DAG (ValidateSubtaskDag holds).
  std::vector<PlaceTarget> targets;       // Parallel to subtasks.
  std::vector<Goal> goals;
  int max_rounds = 0;              // Single-arm action budget (Ravens max_steps).
  std::vector<std::string> notes;  // Generation remarks, e.g. counts reduced to fit the workspace.
};

// A full 3D pose in the world frame, as a simulator reports it.
struct ObjectPose3 {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

using ObjectPoseMap = std::map<std::string, ObjectPose3>;

// Pointer to the object with this id, nullptr when absent.
const TaskObject* FindObject(const Episode& episode, absl::string_view id);

// Pose of an object standing upright at (pose, z).
ObjectPose3 PoseFromSe2(const domain::Se2Pose& pose, double z_m);

// Initial poses of every object of the episode.
ObjectPoseMap InitialPoses(const Episode& episode);

// Where a cloth corner node's centre is: poses[ClothCornerId(cloth.id, corner)] when the map has it (a
// simulator reports the nodes), else the cloth lying flat at its pose in the map (or its initial pose).
// INVALID_ARGUMENT when `corner` is not 0..3 or the object is no cloth.
absl::StatusOr<Eigen::Vector3d> ClothCornerPosition(const TaskObject& cloth, int corner,
                                                    const ObjectPoseMap& poses);

// Yaw of the object's x axis projected on the table plane (atan2), in (-pi, pi].
double YawOf(const Eigen::Quaterniond& orientation);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_EPISODE_H_
