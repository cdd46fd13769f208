#include "tools/bench/physical_bound.h"

#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/cell/cell_config.h"
#include "sim/tasks/oracle.h"
#include "sim/tasks/scene_text.h"
#include "sim/tasks/task_registry.h"
#include "services/coordinator/motion/reach_bound.h"
#include "services/coordinator/motion/testing/family_scenes.h"

namespace exs2d::bench {

namespace tasks = sim::tasks;

absl::StatusOr<std::unique_ptr<PhysicalBound>> PhysicalBound::Create(const std::string& cell_file) {
  absl::StatusOr<cell::CellConfig> config = cell::LoadCellConfigFile(cell_file);
  if (!config.ok()) return config.status();
  absl::StatusOr<std::unique_ptr<cell::CellModel>> cell = cell::CellModel::Create(*config);
  if (!cell.ok()) return cell.status();
  auto shared = std::shared_ptr<const cell::CellModel>(*std::move(cell));
  absl::StatusOr<std::unique_ptr<AnalyticReachBound>> analytic = AnalyticReachBound::Create(shared);
  if (!analytic.ok()) return analytic.status();
  return std::unique_ptr<PhysicalBound>(new PhysicalBound(shared, *std::move(analytic)));
}

absl::StatusOr<EpisodeBound> PhysicalBound::Compute(absl::string_view family, uint64_t seed,
                                                    absl::string_view split) const {
  absl::StatusOr<tasks::Split> parsed_split = tasks::ParseSplit(split);
  if (!parsed_split.ok()) return parsed_split.status();
  // The sim world's reset generates with the same call (same seed, split and cell workspace).
  const cell::WorkspaceConfig& workspace = cell_->config().workspace;
  tasks::GenerateOptions options;
  options.seed = seed;
  options.split = *parsed_split;
  options.workspace = {workspace.x_min_m, workspace.x_max_m, workspace.y_min_m, workspace.y_max_m};
  absl::StatusOr<tasks::Episode> episode = tasks::GenerateEpisode(family, options);
  if (!episode.ok()) return episode.status();
  absl::StatusOr<std::vector<tasks::OracleAction>> oracle = tasks::OracleActions(*episode);
  if (!oracle.ok()) return oracle.status();

  const domain::SceneDescription scene = tasks::DescribeScene(*episode, tasks::InitialPoses(*episode));
  std::map<std::string, const domain::SceneObject*> object_of;
  for (const domain::SceneObject& object : scene.objects) object_of[object.id] = &object;
  std::vector<coordinator::PickPlaceAction> actions;
  for (const tasks::OracleAction& o : *oracle) {
    auto object = object_of.find(o.object_id);
    if (object == object_of.end()) {
      return absl::InternalError(absl::StrCat(family, " seed ", seed, ": subtask ", o.subtask_id,
                                              " picks unknown object ", o.object_id));
    }
    actions.push_back(coordinator::testing::ToPickPlaceAction(o, *object->second));
  }
  absl::StatusOr<coordinator::ReachAwareBound> bound =
      coordinator::ComputeReachAwareBound(*cell_, episode->subtasks, actions);
  if (!bound.ok()) return bound.status();
  absl::StatusOr<AnalyticBoundResult> analytic = analytic_->Compute(episode->subtasks, actions);
  if (!analytic.ok()) return analytic.status();
  EpisodeBound result;
  result.rounds = bound->bound.with_pipelining();
  result.reach_rounds = analytic->rounds;
  result.subtasks = static_cast<int>(episode->subtasks.size());
  result.relays = bound->relays;
  result.unreachable = bound->unreachable;
  result.only_by_arm.assign(cell_->arms().size(), 0);
  for (const coordinator::SubtaskReach& reach : bound->reach) {
    int arms = 0;
    int last = -1;
    for (size_t k = 0; k < reach.pick.size(); ++k) {
      if (reach.pick[k] && reach.place[k]) {
        ++arms;
        last = static_cast<int>(k);
      }
    }
    if (arms == 1) ++result.only_by_arm[last];
  }
  return result;
}

}  // namespace exs2d::bench
