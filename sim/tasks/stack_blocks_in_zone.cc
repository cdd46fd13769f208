#include "sim/tasks/stack_blocks_in_zone.h"

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/substitute.h"
#include "common/status/status_macros.h"
#include "sim/tasks/family_helpers.h"
#include "sim/tasks/footprint_sampler.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/palette.h"

namespace exs2d::sim::tasks {
namespace {

constexpr int kMinBlocks = 3;
constexpr int kMaxBlocks = 5;

}  // namespace

absl::StatusOr<Episode> StackBlocksInZone::Generate(const GenerateOptions& options) const {
  ASSIGN_OR_RETURN(Episode episode, StartEpisode(kName, options));
  SeededRandom random = EpisodeRandom(kName, options);

  std::vector<std::string> colors = ColorsForSplit(options.split);
  random.Shuffle(colors);
  int block_count = random.UniformInt(kMinBlocks, kMaxBlocks);
  const std::string zone_color = colors[kMaxBlocks];  // Never a block colour.

  std::vector<TaskObject> objects;
  for (;;) {
    objects.clear();
    ASSIGN_OR_RETURN(TaskObject zone, MakeZone(absl::StrCat("zone_", zone_color), zone_color, kZoneSizeM));
    objects.push_back(std::move(zone));
    for (int i = 0; i < block_count; ++i) {
      ASSIGN_OR_RETURN(TaskObject block, MakeBlock(absl::StrCat("block_", colors[i]), colors[i]));
      objects.push_back(std::move(block));
    }
    if (LayoutOnTable(objects, options.workspace, random, kSceneAttempts, kPerObjectAttempts)) break;
    if (block_count == kMinBlocks)
      return WorkspaceTooSmall(kName, options.workspace, "a 0.12 m zone and 3 blocks");
    --block_count;
    episode.notes.push_back(absl::StrCat("reduced to ", block_count, " blocks to fit the workspace"));
  }
  episode.objects = objects;
  const TaskObject& zone = episode.objects[0];

  const std::string& c = zone_color;
  episode.instruction =
      ChooseInstruction({absl::Substitute("stack all the blocks on the $0 zone", c),
                         absl::Substitute("build a tower of all the blocks in the $0 zone", c),
                         absl::Substitute("put every block on the $0 zone, one on top of another", c),
                         absl::Substitute("pile all the blocks up on the $0 zone", c)},
                        random, episode);

  for (int i = 0; i < block_count; ++i) {
    const TaskObject& block = episode.objects[1 + i];
    PlaceTarget target;
    target.subtask_id = SubtaskId(i);
    target.object_id = block.id;
    target.pose = {zone.pose.x_m, zone.pose.y_m, zone.pose.yaw_rad};
    target.z_m = i * kBlockSizeM;
    if (i == 0) {
      target.target_object_id = zone.id;
      episode.subtasks.push_back(MakeSubtask(
          i, absl::StrCat("put the ", block.description, " on the ", zone.description), block, zone, {}));
    } else {
      const TaskObject& below = episode.objects[i];
      target.target_object_id = below.id;
      target.stack_on_object_id = below.id;
      episode.subtasks.push_back(
          MakeSubtask(i, absl::StrCat("put the ", block.description, " on the ", below.description), block,
                      below, {SubtaskId(i - 1)}));
    }
    episode.targets.push_back(target);
  }

  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kStack;
  for (int i = 0; i < block_count; ++i) goal.object_ids.push_back(episode.objects[1 + i].id);
  goal.target_ids = {zone.id};
  goal.weight = 1.0;
  goal.level_height_m = kBlockSizeM;
  goal.z_tolerance_m = kZTolerance;
  goal.zone_half_x_m = 0.5 * kZoneSizeM;
  goal.zone_half_y_m = 0.5 * kZoneSizeM;
  episode.goals.push_back(goal);
  episode.max_rounds = block_count + 2;
  return episode;
}

}  // namespace exs2d::sim::tasks
