#include "sim/tasks/carry_tray_to_stand.h"

#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "sim/tasks/family_helpers.h"
#include "sim/tasks/footprint_sampler.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/palette.h"

namespace exs2d::sim::tasks {
namespace {

// Far from the arm bases (x = 0): close to them a tool-down wrist cannot follow a 15 cm carry on one IK
// branch.
constexpr double kTrayEdgeOffsetM = 0.125;
constexpr double kStandEdgeOffsetM = 0.07;
constexpr double kEdgeJitterM = 0.005;
constexpr double kMaxAbsYM = 0.04;
constexpr double kMaxTurnRad = 0.1;

}  // namespace

absl::StatusOr<Episode> CarryTrayToStand::Generate(const GenerateOptions& options) const {
  ASSIGN_OR_RETURN(Episode episode, StartEpisode(kName, options));
  SeededRandom random = EpisodeRandom(kName, options);
  const Workspace& w = options.workspace;

  std::vector<std::string> colors = ColorsForSplit(options.split);
  random.Shuffle(colors);
  ASSIGN_OR_RETURN(TaskObject tray, MakeTray("tray", colors[0]));
  ASSIGN_OR_RETURN(TaskObject payload, MakeBlock(absl::StrCat("block_", colors[1]), colors[1]));
  ASSIGN_OR_RETURN(TaskObject stand, MakeStand("stand", colors[2]));
  payload.friction = kTrayFriction;

  const double y_mid = 0.5 * (w.y_min_m + w.y_max_m);
  tray.pose = {w.x_min_m + kTrayEdgeOffsetM + random.Uniform(-kEdgeJitterM, kEdgeJitterM),
               y_mid + random.Uniform(-kMaxAbsYM, kMaxAbsYM),
               M_PI / 2 + random.Uniform(-kMaxTurnRad, kMaxTurnRad)};
  stand.pose = {w.x_max_m - kStandEdgeOffsetM + random.Uniform(-kEdgeJitterM, kEdgeJitterM),
                y_mid + random.Uniform(-kMaxAbsYM, kMaxAbsYM),
                M_PI / 2 + random.Uniform(-kMaxTurnRad, kMaxTurnRad)};
  // The payload rides in the middle of the plate at its own yaw.
  payload.pose = {tray.pose.x_m, tray.pose.y_m, random.Uniform(-M_PI, M_PI)};
  payload.z_m = kTrayPlateThicknessM;
  payload.support_id = tray.id;
  const OrientedRect tray_rect = PlaceFootprint(FootprintOf(tray.boxes), tray.pose);
  const OrientedRect stand_rect = PlaceFootprint(FootprintOf(stand.boxes), stand.pose);
  if (!RectInside(tray_rect, w, 0.0) || !RectInside(stand_rect, w, 0.0) ||
      RectsOverlap(tray_rect, stand_rect, 0.01)) {
    return WorkspaceTooSmall(kName, w, "a 0.34 m tray and its stand side by side, 0.3 m deep");
  }
  episode.objects = {stand, tray, payload};

  episode.instruction =
      ChooseInstruction({"put the tray on the stand", "lift the tray with both arms and set it on the stand",
                         "carry the tray by both handles onto the stand without dropping the block",
                         "move the tray with the block on it onto the stand, holding it level"},
                        random, episode);

  const char* const sides[] = {"left", "right"};
  for (int i = 0; i < 2; ++i) {
    // Left is +y in the world; the tray and the stand both lie along world y (turned by under 0.15 rad), so
    // their +x ends are the left ones.
    const double offset = i == 0 ? kTrayHandleOffsetM : -kTrayHandleOffsetM;
    domain::Subtask subtask = MakeSubtask(i,
                                          absl::StrCat("put the ", sides[i], " handle of the ",
                                                       tray.description, " on the ", stand.description),
                                          tray, stand, {});
    subtask.simultaneity_group = std::string(kGroup);
    episode.subtasks.push_back(std::move(subtask));
    PlaceTarget target;
    target.subtask_id = SubtaskId(i);
    target.object_id = tray.id;
    target.target_object_id = stand.id;
    target.pose = stand.pose;
    target.z_m = kStandHeightM;
    target.has_grasp_point = true;
    target.grasp_point_m = Eigen::Vector2d(offset, 0.0);
    episode.targets.push_back(target);
  }

  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kCarry;
  goal.weight = 1.0;
  goal.object_ids = {tray.id};
  goal.target_ids = {stand.id};
  goal.carried_ids = {payload.id};
  goal.end_points_m = {Eigen::Vector2d(kTrayHandleOffsetM, 0.0), Eigen::Vector2d(-kTrayHandleOffsetM, 0.0)};
  goal.pos_tolerance_m = kEndPosTolerance;
  goal.z_tolerance_m = kEndHeightTolerance;
  goal.rim_height_m = kStandHeightM;
  goal.zone_half_x_m = kTrayMiddleHalfM;
  goal.zone_half_y_m = kTrayMiddleHalfM;
  goal.level_height_m = kTrayPlateThicknessM;
  episode.goals.push_back(goal);
  episode.max_rounds = static_cast<int>(episode.subtasks.size()) + 2;
  return episode;
}

}  // namespace exs2d::sim::tasks
