#include "sim/tasks/fold_cloth.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "sim/tasks/family_helpers.h"
#include "sim/tasks/footprint_sampler.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/palette.h"

namespace exs2d::sim::tasks {
namespace {

constexpr double kCentreEdgeOffsetM = 0.195;
constexpr double kEdgeJitterM = 0.005;
constexpr double kMaxAbsYM = 0.03;
constexpr double kMaxTurnRad = 0.1;

}  // namespace

absl::StatusOr<Episode> FoldCloth::Generate(const GenerateOptions& options) const {
  ASSIGN_OR_RETURN(Episode episode, StartEpisode(kName, options));
  SeededRandom random = EpisodeRandom(kName, options);
  const Workspace& w = options.workspace;

  std::vector<std::string> colors = ColorsForSplit(options.split);
  // Not brown: a large flat brown plate is what the classical grounder reads as the kit.
  colors.erase(std::remove(colors.begin(), colors.end(), "brown"), colors.end());
  random.Shuffle(colors);
  ASSIGN_OR_RETURN(TaskObject cloth, MakeCloth(absl::StrCat("cloth_", colors[0]), colors[0]));
  const double y_mid = 0.5 * (w.y_min_m + w.y_max_m);
  cloth.pose = {w.x_min_m + kCentreEdgeOffsetM + random.Uniform(-kEdgeJitterM, kEdgeJitterM),
                y_mid + random.Uniform(-kMaxAbsYM, kMaxAbsYM), random.Uniform(-kMaxTurnRad, kMaxTurnRad)};
  if (!RectInside(PlaceFootprint(FootprintOf(cloth.boxes), cloth.pose), w, 0.0)) {
    return WorkspaceTooSmall(kName, w, "a 0.23 m cloth");
  }
  episode.objects = {cloth};

  episode.instruction =
      ChooseInstruction({"fold the cloth in half", "fold the cloth in half, its near edge onto its far edge",
                         "put the two near corners of the cloth on its two far corners",
                         "fold the cloth away from you with both arms at once"},
                        random, episode);

  // Corner numbering (episode.h): 0 near right, 1 near left, 2 far right, 3 far left (near = -x in the
  // cloth frame, which turns by at most 0.1 rad from the world's; left = +y).
  struct Fold {
    const char* side;
    int corner;
    int onto;
  };
  const Fold folds[] = {{"left", 1, 3}, {"right", 0, 2}};
  const Eigen::Rotation2Dd turn(cloth.pose.yaw_rad);
  for (int i = 0; i < 2; ++i) {
    domain::Subtask subtask =
        MakeSubtask(i,
                    absl::StrCat("fold the near ", folds[i].side, " corner of the ", cloth.description,
                                 " onto its far ", folds[i].side, " corner"),
                    cloth, cloth, {});
    subtask.simultaneity_group = std::string(kGroup);
    episode.subtasks.push_back(std::move(subtask));
    PlaceTarget target;
    target.subtask_id = SubtaskId(i);
    target.object_id = cloth.id;
    target.target_object_id = cloth.id;
    const Eigen::Vector2d shift =
        turn *
        (ClothCornerOffset(cloth, folds[i].onto) - ClothCornerOffset(cloth, folds[i].corner)).head<2>();
    target.pose = {cloth.pose.x_m + shift.x(), cloth.pose.y_m + shift.y(), cloth.pose.yaw_rad};
    target.z_m = cloth.height_m;  // one layer up
    target.has_grasp_point = true;
    target.grasp_point_m = ClothCornerOffset(cloth, folds[i].corner).head<2>();
    target.fold_corner = folds[i].corner;
    target.fold_onto_corner = folds[i].onto;
    episode.targets.push_back(target);
  }

  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kFold;
  goal.weight = 1.0;
  goal.object_ids = {cloth.id};
  goal.target_ids = {cloth.id};
  goal.fold_pairs = {{folds[0].corner, folds[0].onto}, {folds[1].corner, folds[1].onto}};
  goal.pos_tolerance_m = kCornerTolerance;
  episode.goals.push_back(goal);
  episode.max_rounds = static_cast<int>(episode.subtasks.size()) + 2;
  return episode;
}

}  // namespace exs2d::sim::tasks
