#include "sim/tasks/assemble_kit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status/status_macros.h"
#include "sim/tasks/family_helpers.h"
#include "sim/tasks/footprint_sampler.h"
#include "sim/tasks/kit_shape_table.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/palette.h"

namespace exs2d::sim::tasks {
namespace {

constexpr int kMaxCopies = 3;
// Ravens' hole positions in the kit frame (assembling_kits_seq.py).
constexpr double kHoleXY[AssembleKit::kPieceCount][2] = {
    {-0.09, 0.045}, {0.0, 0.045}, {0.09, 0.045}, {-0.045, -0.045}, {0.045, -0.045}};

// Names the holes of one repeated shape by where they lie relative to each other.
void NameDuplicateHoles(std::vector<TaskObject*>& holes) {
  if (holes.size() < 2) return;
  double min_x = holes[0]->pose.x_m, max_x = min_x, min_y = holes[0]->pose.y_m, max_y = min_y;
  for (const TaskObject* hole : holes) {
    min_x = std::min(min_x, hole->pose.x_m);
    max_x = std::max(max_x, hole->pose.x_m);
    min_y = std::min(min_y, hole->pose.y_m);
    max_y = std::max(max_y, hole->pose.y_m);
  }
  const bool along_y = (max_y - min_y) >= (max_x - min_x);
  std::sort(holes.begin(), holes.end(), [along_y](const TaskObject* a, const TaskObject* b) {
    return along_y ? a->pose.y_m < b->pose.y_m : a->pose.x_m < b->pose.x_m;
  });
  // Ascending y runs right to left; ascending x runs bottom (near the arms) to top.
  const std::vector<std::string> words = along_y ? std::vector<std::string>{"right", "middle", "left"}
                                                 : std::vector<std::string>{"bottom", "middle", "top"};
  for (size_t i = 0; i < holes.size(); ++i) {
    const std::string& word = holes.size() == 2 ? words[i == 0 ? 0 : 2] : words[i];
    holes[i]->description = absl::StrCat(word, " ", holes[i]->label, " hole");
  }
}

}  // namespace

absl::StatusOr<Episode> AssembleKit::Generate(const GenerateOptions& options) const {
  ASSIGN_OR_RETURN(Episode episode, StartEpisode(kName, options));
  SeededRandom random = EpisodeRandom(kName, options);

  std::vector<const KitShapeSpec*> shapes_of_split;
  for (const KitShapeSpec& spec : KitShapes()) {
    if (spec.split == options.split) shapes_of_split.push_back(&spec);
  }
  std::vector<const KitShapeSpec*> shapes;
  std::map<std::string, int> copies;
  while (static_cast<int>(shapes.size()) < kPieceCount) {
    const KitShapeSpec* spec =
        shapes_of_split[random.UniformInt(0, static_cast<int>(shapes_of_split.size()) - 1)];
    if (copies[spec->label] >= kMaxCopies) continue;
    ++copies[spec->label];
    shapes.push_back(spec);
  }
  std::vector<std::string> colors = ColorsForSplit(options.split);
  random.Shuffle(colors);

  std::vector<TaskObject> objects;
  objects.push_back(MakeKit("kit"));
  for (int i = 0; i < kPieceCount; ++i) {
    ASSIGN_OR_RETURN(TaskObject piece,
                     MakeStrokePiece(absl::StrCat("piece_", colors[i], "_", shapes[i]->label),
                                     domain::ObjectCategory::kKitPiece, colors[i], shapes[i]->label,
                                     shapes[i]->strokes, kKitPieceHeightM, shapes[i]->yaw_symmetry_rad));
    objects.push_back(std::move(piece));
  }
  if (!LayoutOnTable(objects, options.workspace, random, kSceneAttempts, kPerObjectAttempts)) {
    return WorkspaceTooSmall(kName, options.workspace, "a 0.28 x 0.20 m kit and 5 pieces");
  }
  const TaskObject kit = objects.front();
  const Eigen::Rotation2Dd kit_rotation(kit.pose.yaw_rad);
  std::vector<TaskObject> holes;
  for (int i = 0; i < kPieceCount; ++i) {
    TaskObject hole = MakeKitHole(absl::StrCat("kit_hole_", i + 1), shapes[i]->label, shapes[i]->strokes,
                                  shapes[i]->yaw_symmetry_rad, kit.id);
    const Eigen::Vector2d xy = Eigen::Vector2d(kit.pose.x_m, kit.pose.y_m) +
                               kit_rotation * Eigen::Vector2d(kHoleXY[i][0], kHoleXY[i][1]);
    hole.pose = {xy.x(), xy.y(), std::remainder(kit.pose.yaw_rad + random.Uniform(-M_PI, M_PI), 2.0 * M_PI)};
    hole.z_m = kKitThicknessM;
    holes.push_back(std::move(hole));
  }
  std::map<std::string, std::vector<TaskObject*>> holes_by_shape;
  for (TaskObject& hole : holes) holes_by_shape[hole.label].push_back(&hole);
  for (auto& [label, group] : holes_by_shape) NameDuplicateHoles(group);

  episode.objects.push_back(kit);
  episode.objects.insert(episode.objects.end(), holes.begin(), holes.end());
  episode.objects.insert(episode.objects.end(), objects.begin() + 1, objects.end());

  // Ravens' sequential variant visits the pieces in shuffled order.
  std::vector<int> order(kPieceCount);
  for (int i = 0; i < kPieceCount; ++i) order[i] = i;
  random.Shuffle(order);
  std::vector<std::string> clauses;
  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kPose;
  goal.weight = 1.0;
  goal.pos_tolerance_m = kPosTolerance;
  goal.yaw_tolerance_rad = kYawToleranceRad;
  for (const TaskObject& hole : holes) goal.target_ids.push_back(hole.id);
  for (int n = 0; n < kPieceCount; ++n) {
    const int i = order[n];
    const TaskObject& piece = objects[1 + i];
    const TaskObject& hole = holes[i];
    const std::string clause = absl::StrCat("the ", piece.description, " in the ", hole.description);
    clauses.push_back(clause);
    episode.subtasks.push_back(MakeSubtask(n, absl::StrCat("put ", clause), piece, hole, {}));
    PlaceTarget target;
    target.subtask_id = SubtaskId(n);
    target.object_id = piece.id;
    target.target_object_id = hole.id;
    target.pose = hole.pose;
    target.z_m = kKitThicknessM;
    episode.targets.push_back(target);
    goal.object_ids.push_back(piece.id);
    std::vector<std::string> allowed;
    for (const TaskObject* same_shape : holes_by_shape[piece.label]) allowed.push_back(same_shape->id);
    std::sort(allowed.begin(), allowed.end());
    goal.allowed_targets.push_back(allowed);
  }
  episode.goals.push_back(goal);

  episode.instruction =
      ChooseInstruction({"assemble the kit", "put all the shapes inside the holes they fit in",
                         "put each piece into the kit hole of the same shape",
                         absl::StrCat("put ", absl::StrJoin(clauses.begin(), clauses.end() - 1, ", "),
                                      " and ", clauses.back())},
                        random, episode);
  episode.max_rounds = kPieceCount + 2;
  return episode;
}

}  // namespace exs2d::sim::tasks
