#include "sim/tasks/blocks_in_bowls.h"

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

constexpr int kMinBowls = 5;
constexpr int kMaxBowls = 7;
constexpr int kMinBlocks = 5;
constexpr int kMaxDistractors = 6;

struct Counts {
  int bowls = 0;
  int blocks = 0;
  std::vector<bool> distractor_is_bowl;
};

// One step down the reduction order of the header; false at the minimum scene.
bool Reduce(Counts& counts) {
  if (!counts.distractor_is_bowl.empty()) {
    counts.distractor_is_bowl.pop_back();
  } else if (counts.bowls > counts.blocks) {
    --counts.bowls;
  } else if (counts.blocks > kMinBlocks) {
    --counts.blocks;
    --counts.bowls;
  } else {
    return false;
  }
  return true;
}

}  // namespace

absl::StatusOr<Episode> BlocksInBowls::Generate(const GenerateOptions& options) const {
  ASSIGN_OR_RETURN(Episode episode, StartEpisode(kName, options));
  SeededRandom random = EpisodeRandom(kName, options);

  std::vector<std::string> colors = ColorsForSplit(options.split);
  random.Shuffle(colors);
  Counts counts;
  counts.bowls = random.UniformInt(kMinBowls, std::min<int>(kMaxBowls, colors.size()));
  counts.blocks = random.UniformInt(kMinBlocks, counts.bowls);
  const int free_colors = static_cast<int>(colors.size()) - counts.bowls;
  const int distractors = std::min(random.UniformInt(0, kMaxDistractors), free_colors);
  for (int i = 0; i < distractors; ++i) counts.distractor_is_bowl.push_back(random.Bernoulli(0.5));

  // Bowls first: they are the largest footprints, so the sampler fits them while the table is empty.
  std::vector<TaskObject> objects;
  for (;;) {
    objects.clear();
    for (int i = 0; i < counts.bowls; ++i) {
      ASSIGN_OR_RETURN(TaskObject bowl, MakeBowl(absl::StrCat("bowl_", colors[i]), colors[i]));
      objects.push_back(std::move(bowl));
    }
    for (size_t k = 0; k < counts.distractor_is_bowl.size(); ++k) {
      if (!counts.distractor_is_bowl[k]) continue;
      const std::string& color = colors[counts.bowls + k];
      ASSIGN_OR_RETURN(TaskObject bowl, MakeBowl(absl::StrCat("bowl_", color), color));
      objects.push_back(std::move(bowl));
    }
    for (int i = 0; i < counts.blocks; ++i) {
      ASSIGN_OR_RETURN(TaskObject block, MakeBlock(absl::StrCat("block_", colors[i]), colors[i]));
      objects.push_back(std::move(block));
    }
    for (size_t k = 0; k < counts.distractor_is_bowl.size(); ++k) {
      if (counts.distractor_is_bowl[k]) continue;
      const std::string& color = colors[counts.bowls + k];
      ASSIGN_OR_RETURN(TaskObject block, MakeBlock(absl::StrCat("block_", color), color));
      objects.push_back(std::move(block));
    }
    if (LayoutOnTable(objects, options.workspace, random, kSceneAttempts, kPerObjectAttempts)) break;
    if (!Reduce(counts)) {
      return WorkspaceTooSmall(kName, options.workspace, "5 bowls of 0.12 m and 5 blocks");
    }
    episode.notes.push_back(absl::StrCat("reduced to ", counts.bowls, " bowls, ", counts.blocks,
                                         " blocks and ", counts.distractor_is_bowl.size(),
                                         " distractors to fit the workspace"));
  }
  episode.objects = objects;

  episode.instruction = ChooseInstruction(
      {"put the blocks in the bowls with matching colors", "place each block in the bowl of the same color",
       "put every block into the bowl that matches its color", "sort the blocks into the bowls by color"},
      random, episode);

  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kPose;
  goal.weight = 1.0;
  goal.pos_tolerance_m = kPosTolerance;
  goal.yaw_tolerance_rad = 0.0;
  for (int i = 0; i < counts.bowls; ++i) goal.target_ids.push_back(episode.objects[i].id);
  for (int i = 0; i < counts.blocks; ++i) {
    const TaskObject* block = FindObject(episode, absl::StrCat("block_", colors[i]));
    const TaskObject* bowl = FindObject(episode, absl::StrCat("bowl_", colors[i]));
    episode.subtasks.push_back(MakeSubtask(
        i, absl::StrCat("put the ", block->description, " in the ", bowl->description), *block, *bowl, {}));
    PlaceTarget target;
    target.subtask_id = SubtaskId(i);
    target.object_id = block->id;
    target.target_object_id = bowl->id;
    target.pose = {bowl->pose.x_m, bowl->pose.y_m, block->pose.yaw_rad};
    target.z_m = kBowlFloorThicknessM;
    target.yaw_free = true;
    episode.targets.push_back(target);
    goal.object_ids.push_back(block->id);
    goal.allowed_targets.push_back({bowl->id});
  }
  episode.goals.push_back(goal);
  episode.max_rounds = counts.blocks + 2;
  return episode;
}

}  // namespace exs2d::sim::tasks
