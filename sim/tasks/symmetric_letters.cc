#include "sim/tasks/symmetric_letters.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/substitute.h"
#include "common/status/status_macros.h"
#include "sim/tasks/family_helpers.h"
#include "sim/tasks/footprint_sampler.h"
#include "sim/tasks/letter_table.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/palette.h"

namespace exs2d::sim::tasks {
namespace {

constexpr int kMinLetters = 4;
constexpr int kMaxLetters = 6;
constexpr int kMaxTargets = 3;

}  // namespace

absl::StatusOr<Episode> SymmetricLetters::Generate(const GenerateOptions& options) const {
  ASSIGN_OR_RETURN(Episode episode, StartEpisode(kName, options));
  SeededRandom random = EpisodeRandom(kName, options);

  std::vector<const LetterSpec*> symmetric;
  std::vector<const LetterSpec*> asymmetric;
  for (const LetterSpec& spec : Letters()) {
    if (spec.split != options.split) continue;
    (spec.horizontal_axis_symmetric ? symmetric : asymmetric).push_back(&spec);
  }
  random.Shuffle(symmetric);
  random.Shuffle(asymmetric);
  std::vector<std::string> colors = ColorsForSplit(options.split);
  random.Shuffle(colors);

  int letter_count = random.UniformInt(kMinLetters, kMaxLetters);
  const int target_count = random.UniformInt(
      1, std::min<int>({kMaxTargets, static_cast<int>(symmetric.size()), letter_count - 1}));
  int other_count = std::min<int>(letter_count - target_count, asymmetric.size());
  const std::string zone_color = colors.back();  // Letters use the others: at most 6 of the 7.

  std::vector<TaskObject> objects;
  for (;;) {
    objects.clear();
    ASSIGN_OR_RETURN(TaskObject zone, MakeZone(absl::StrCat("zone_", zone_color), zone_color, kZoneSizeM));
    objects.push_back(std::move(zone));
    for (int i = 0; i < target_count + other_count; ++i) {
      const LetterSpec& spec = i < target_count ? *symmetric[i] : *asymmetric[i - target_count];
      ASSIGN_OR_RETURN(TaskObject letter,
                       MakeStrokePiece(absl::StrCat("letter_", spec.label), domain::ObjectCategory::kLetter,
                                       colors[i], spec.label, spec.strokes, kLetterHeightM, 2.0 * M_PI));
      objects.push_back(std::move(letter));
    }
    if (LayoutOnTable(objects, options.workspace, random, kSceneAttempts, kPerObjectAttempts)) break;
    if (target_count + other_count <= kMinLetters || other_count <= 1) {
      return WorkspaceTooSmall(kName, options.workspace, "a 0.15 m zone and 4 letters");
    }
    --other_count;
    episode.notes.push_back(
        absl::StrCat("reduced to ", target_count + other_count, " letters to fit the workspace"));
  }
  // Targets first and others after in `objects`; shuffle the listing so position does not give them away.
  TaskObject zone = objects.front();
  std::vector<TaskObject> letters(objects.begin() + 1, objects.end());
  std::vector<std::string> target_ids;
  std::vector<std::string> other_ids;
  for (int i = 0; i < static_cast<int>(letters.size()); ++i) {
    (i < target_count ? target_ids : other_ids).push_back(letters[i].id);
  }
  random.Shuffle(letters);
  episode.objects.push_back(zone);
  episode.objects.insert(episode.objects.end(), letters.begin(), letters.end());

  const std::string& c = zone_color;
  episode.instruction = ChooseInstruction(
      {absl::Substitute("put the letters with a horizontal axis of symmetry in the $0 zone", c),
       absl::Substitute("move every letter that is symmetric about a horizontal axis into the $0 zone", c),
       absl::Substitute("place the letters whose top and bottom halves mirror each other in the $0 zone", c),
       absl::Substitute("find the letters with a horizontal line of symmetry and put them in the $0 zone",
                        c)},
      random, episode);

  // 2 x 2 grid of cells in the zone frame, diagonal cells first so two letters sit far apart.
  const double q = 0.25 * kZoneSizeM;
  const Eigen::Vector2d cells[] = {{-q, -q}, {q, q}, {-q, q}, {q, -q}};
  const Eigen::Rotation2Dd zone_rotation(zone.pose.yaw_rad);
  for (int i = 0; i < target_count; ++i) {
    const TaskObject* letter = FindObject(episode, target_ids[i]);
    const Eigen::Vector2d xy = Eigen::Vector2d(zone.pose.x_m, zone.pose.y_m) + zone_rotation * cells[i];
    PlaceTarget target;
    target.subtask_id = SubtaskId(i);
    target.object_id = letter->id;
    target.target_object_id = zone.id;
    target.pose = {xy.x(), xy.y(), letter->pose.yaw_rad};
    target.z_m = 0.0;
    target.yaw_free = true;
    episode.targets.push_back(target);
    episode.subtasks.push_back(MakeSubtask(
        i, absl::StrCat("put the ", letter->description, " in the ", zone.description), *letter, zone, {}));
  }

  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kZone;
  goal.object_ids = target_ids;
  goal.excluded_object_ids = other_ids;
  goal.target_ids = {zone.id};
  goal.weight = 1.0;
  goal.zone_half_x_m = 0.5 * kZoneSizeM;
  goal.zone_half_y_m = 0.5 * kZoneSizeM;
  episode.goals.push_back(goal);
  episode.max_rounds = target_count + 2;
  return episode;
}

}  // namespace exs2d::sim::tasks
