#include "sim/tasks/roll_in_bowl_then_lid.h"

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "sim/tasks/family_helpers.h"
#include "sim/tasks/footprint_sampler.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/palette.h"

namespace exs2d::sim::tasks {

absl::StatusOr<Episode> RollInBowlThenLid::Generate(const GenerateOptions& options) const {
  ASSIGN_OR_RETURN(Episode episode, StartEpisode(kName, options));
  SeededRandom random = EpisodeRandom(kName, options);

  std::vector<std::string> colors = ColorsForSplit(options.split);
  random.Shuffle(colors);
  int sets = random.UniformInt(kMinSets, kMaxSets);

  // Bowls and lids first: the largest footprints, fitted while the table is emptiest.
  std::vector<TaskObject> objects;
  for (;;) {
    objects.clear();
    for (int i = 0; i < sets; ++i) {
      ASSIGN_OR_RETURN(TaskObject bowl, MakeBowl(absl::StrCat("bowl_", colors[i]), colors[i]));
      objects.push_back(std::move(bowl));
    }
    for (int i = 0; i < sets; ++i) {
      ASSIGN_OR_RETURN(TaskObject lid, MakeLid(absl::StrCat("lid_", colors[i]), colors[i]));
      objects.push_back(std::move(lid));
    }
    for (int i = 0; i < sets; ++i) {
      ASSIGN_OR_RETURN(TaskObject roll, MakeRoll(absl::StrCat("roll_", colors[i]), colors[i]));
      objects.push_back(std::move(roll));
    }
    if (LayoutOnTable(objects, options.workspace, random, kSceneAttempts, kPerObjectAttempts)) break;
    if (sets <= kMinSets) {
      return WorkspaceTooSmall(kName, options.workspace, "2 bowls of 0.12 m, 2 lids of 0.124 m and 2 rolls");
    }
    --sets;
    episode.notes.push_back(absl::StrCat("reduced to ", sets, " sets to fit the workspace"));
  }
  episode.objects = objects;

  episode.instruction = ChooseInstruction(
      {"put each roll in its bowl and cover it with its lid",
       "put the rolls in the bowls of the same color, then cover each bowl with its lid",
       "place every roll into the matching bowl and put the matching lid on top",
       "drop each roll into the bowl of its color, then close that bowl with the lid of the same color"},
      random, episode);

  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kCover;
  goal.weight = 1.0;
  goal.pos_tolerance_m = kRollPosTolerance;
  goal.cover_pos_tolerance_m = kLidPosTolerance;
  goal.z_tolerance_m = kLidHeightTolerance;
  goal.tilt_tolerance_rad = kLidTiltTolerance;
  goal.rim_height_m = kBowlHeightM;
  for (int i = 0; i < sets; ++i) {
    const TaskObject* roll = FindObject(episode, absl::StrCat("roll_", colors[i]));
    const TaskObject* bowl = FindObject(episode, absl::StrCat("bowl_", colors[i]));
    episode.subtasks.push_back(MakeSubtask(
        i, absl::StrCat("put the ", roll->description, " in the ", bowl->description), *roll, *bowl, {}));
    PlaceTarget target;
    target.subtask_id = SubtaskId(i);
    target.object_id = roll->id;
    target.target_object_id = bowl->id;
    target.pose = {bowl->pose.x_m, bowl->pose.y_m, roll->pose.yaw_rad};
    target.z_m = kBowlFloorThicknessM;
    target.yaw_free = true;
    episode.targets.push_back(target);
    goal.object_ids.push_back(roll->id);
    goal.target_ids.push_back(bowl->id);
    goal.cover_ids.push_back(absl::StrCat("lid_", colors[i]));
  }
  for (int i = 0; i < sets; ++i) {
    const TaskObject* lid = FindObject(episode, absl::StrCat("lid_", colors[i]));
    const TaskObject* bowl = FindObject(episode, absl::StrCat("bowl_", colors[i]));
    // The lid covers the bowl only after the roll is in: its predecessor is the same set's roll subtask.
    episode.subtasks.push_back(
        MakeSubtask(sets + i, absl::StrCat("cover the ", bowl->description, " with the ", lid->description),
                    *lid, *bowl, {SubtaskId(i)}));
    PlaceTarget target;
    target.subtask_id = SubtaskId(sets + i);
    target.object_id = lid->id;
    target.target_object_id = bowl->id;
    // At the bowl's yaw (modulo the octagon's 45 degrees): the lid's flats lie over the bowl's walls.
    target.pose = {bowl->pose.x_m, bowl->pose.y_m, bowl->pose.yaw_rad};
    target.z_m = kBowlHeightM;
    episode.targets.push_back(target);
  }
  episode.goals.push_back(goal);
  episode.max_rounds = 2 * sets + 2;
  return episode;
}

}  // namespace exs2d::sim::tasks
