// PlanRound requests built from the benchmark task families' real scene generators
// (sim/tasks: stack-blocks-in-zone, blocks-in-bowls, symmetric-letters, assemble-kit), for
// the motion benchmark and tests. Ground truth stands in for perception and grounding, and the rest is the
// production path: a PlanRound message (the episode's objects at their current poses as DescribeScene reports
// them, one action from the scripted demonstrator tasks::OracleActionFor per grounding candidate, with its
// object ids, arms parked) converted by RoundRequestFromProto, so obstacles come from
// cell::ObstaclesFromScene and a pipelined subtask's place is predicted by the coordinator exactly as for the
// orchestrator's requests.

// NextFamilyRound walks an episode open loop: every action of a plan ends exactly where the oracle puts it
// (a handoff leg leaves its object at the relay point), so every round of a task can be planned in turn.
//
// Frames and units: world frame, meters, radians. Thread-safety: pure functions.
// Status codes: the family generator's (NOT_FOUND for an unknown family, INVALID_ARGUMENT), INTERNAL when
// the episode's oracle actions do not match its subtasks or a plan names an unknown subtask.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_TESTING_FAMILY_SCENES_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_TESTING_FAMILY_SCENES_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/oracle.h"
#include "services/coordinator/motion/round_planner.h"

namespace exs2d::coordinator::testing {

struct FamilyScene {
  std::string family;
  uint64_t seed = 0;
  int round = 0;  // 0 for the first round.
  RoundRequest request;
  int ready_subtasks = 0;  // Of request.actions, how many are ready now (the rest are pipelining candidates).
  sim::tasks::Episode episode;
  sim::tasks::ObjectPoseMap poses;  // Current object poses (missing: initial pose).

  bool finished() const { return request.done.size() == request.subtasks.size(); }
};

// The episode of `family` for `seed` (evaluation split) in the planner's cell workspace, as its first round.
absl::StatusOr<FamilyScene> MakeFamilyScene(const RoundPlanner& planner, const std::string& family,
                                            uint64_t seed);

// The round planner's action for a scripted-demonstrator action; `object` is the picked scene object (its
// size is the held box).
PickPlaceAction ToPickPlaceAction(const sim::tasks::OracleAction& oracle,
                                  const domain::SceneObject& object);

// `per_family` seeds (first_seed, first_seed + 1, ...) of every family, in docs/architecture.md §5 order.
absl::StatusOr<std::vector<FamilyScene>> MakeFamilyScenes(const RoundPlanner& planner, int per_family,
                                                          uint64_t first_seed = 1);

// The round after `plan` (planned for `scene`) ran as planned; finished() when every subtask is done.
absl::StatusOr<FamilyScene> NextFamilyRound(const RoundPlanner& planner, const FamilyScene& scene,
                                            const RoundPlan& plan);

}  // namespace exs2d::coordinator::testing

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_TESTING_FAMILY_SCENES_H_
