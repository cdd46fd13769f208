// Plain data of a single-arm demonstration dataset (the "exs2d-demos" format, version 1; the on-disk layout
// is in common/demos/README.md). The simulated cell's oracle recorder (tools/demos) and the lab cell's
// kinesthetic recorder write it with DemoWriter; the learned grounding agent reads it with DemoDataset.
// No protobuf and no simulator types here.
//
// Frames and units: the world (cell) frame of docs/architecture.md §4 (origin on the table surface, z up),
// meters, radians. Images as observation::RgbdObservation: colour RGB8, depth in meters (0 = invalid), the
// camera's optical frame (x right, y down, z forward) in the world. Thread-safety: plain values.
#ifndef EXS2D_COMMON_DEMOS_DEMO_TYPES_H_
#define EXS2D_COMMON_DEMOS_DEMO_TYPES_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"
#include "common/geometry/camera_intrinsics.h"
#include "common/geometry/workspace_bounds.h"
#include "common/observation/proto_observation.h"

namespace exs2d::demos {

inline constexpr absl::string_view kFormatName = "exs2d-demos";
inline constexpr int kFormatVersion = 1;
// Depth PNG value v means v * kDepthScaleM meters (0 = invalid): 0.1 mm steps, at most 6.5535 m.
inline constexpr double kDepthScaleM = 0.0001;

// Who produced the demonstrations: the simulated cell's scripted oracle or a person guiding a real arm.
enum class DemoSource { kSimOracle, kKinesthetic };
// "sim-oracle" / "kinesthetic".
absl::string_view DemoSourceName(DemoSource source);

// What the whole dataset is (dataset.json, apart from the counts the writer adds).
struct DatasetInfo {
  DemoSource source = DemoSource::kSimOracle;
  std::string split = "train";        // "train" or "eval"; every episode has this split.
  uint64_t seed = 0;                  // The first episode seed (the recorder's --seed_start); 0 when unused.
  std::vector<std::string> families;  // Task families asked for (episode families are added when missing).
  std::string created_by;             // The command line that made it.
};

// The workspace rectangle and height range objects lie in (world frame, m): the grounding's own type.
using WorkspaceBounds = geometry::WorkspaceBounds;

// One episode's fixed facts (episode.json). Every step's observation has these intrinsics and camera pose.
struct EpisodeHeader {
  std::string id;           // Folder name: [A-Za-z0-9_.-]+, not "." or "..", unique in the dataset.
  std::string family;       // e.g. "blocks-in-bowls"; a free name for kinesthetic tasks.
  uint64_t seed = 0;        // Episode seed (0 for kinesthetic data).
  std::string split;        // Must equal DatasetInfo::split.
  std::string instruction;  // The task's instruction l_t.
  std::string cell_id;      // Which cell recorded it (observation cell_id); may be empty.
  WorkspaceBounds workspace;
  geometry::CameraIntrinsics intrinsics;
  Eigen::Isometry3d camera_in_world = Eigen::Isometry3d::Identity();
};

// A demonstrated pick or place: the suction tool's point (world, m), its yaw about world z (rad) and the
// object: for a pick the object picked, for a place the target it goes to (zone, bowl, kit hole, block).
struct DemoPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  std::string object_id;
};

// One object of the scene's ground truth before a step. position_m is the object frame's origin: the centre
// of its footprint at the object's bottom; yaw_rad its x axis about world z; size_m its bounding box in its
// own frame (x, y footprint; z height).
struct TruthObject {
  std::string id;
  domain::ObjectCategory category = domain::ObjectCategory::kUnknown;
  std::string color;        // Palette name; empty when none.
  std::string label;        // Letter or kit shape; empty when none.
  std::string description;  // Words naming it uniquely in the scene ("left E hole"); may be empty.
  bool movable = true;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
};

// One step: what the camera saw before it, the subtask, what the demonstrator did, and the scene.
struct DemoStep {
  int index = 0;  // 0, 1, 2... in the episode (the writer checks it).
  // Colour and depth images; capture_time is stored. Intrinsics and camera pose must equal the episode's
  // (the reader fills them in from episode.json); cell_id comes from the episode, world_id is not stored.
  observation::RgbdObservation observation;
  domain::Subtask subtask;
  DemoPose pick;
  DemoPose place;
  std::vector<TruthObject> truth;  // Empty when unknown (kinesthetic data).
  // Episode reward in [0, 1] before and after the step; empty = unknown.
  std::optional<double> reward_before;
  std::optional<double> reward_after;
};

// A line of episodes.jsonl: what a trainer needs to pick episodes without opening them.
struct EpisodeSummary {
  std::string id;
  std::string family;
  uint64_t seed = 0;
  std::string split;
  std::string instruction;
  int steps = 0;
  std::optional<double> final_reward;  // The last step's reward_after.
};

struct DemoEpisode {
  EpisodeHeader header;
  std::vector<DemoStep> steps;
};

}  // namespace exs2d::demos

#endif  // EXS2D_COMMON_DEMOS_DEMO_TYPES_H_
