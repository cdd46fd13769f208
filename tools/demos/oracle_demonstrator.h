// The scripted single-arm demonstrator of the simulated cell: carries out one ground-truth subtask in a
// SimWorld with real physics and suction, from the objects' current poses (closed loop). It is the oracle of
// the sim backend's oracle replay test (services/arm_gateway/backends/sim/test/sim_task_episode_test.cc,
// class Oracle), kept step for step so that recorded demonstrations succeed exactly when that test does:
// tasks::OracleActionFor gives the pick and place, sim_test_util's MakePickPlace plans one single-arm round
// (branch-consistent IK columns, high transit, back to the start joints), the arm nearer the place goes
// first, and when neither arm reaches both ends the object is handed over at a free point of the two-arm
// band.
//
// Frames and units: world, meters, radians. Thread-safety: one demonstrator per world and thread; different
// worlds may run in parallel (the planner's kinematics cache is shared and locked).
// Status codes: RunSubtask returns the oracle's errors (INVALID_ARGUMENT for an unknown subtask id); a
// subtask that cannot be planned or executes badly is not an error: it is reported in `problems`.
#ifndef EXS2D_TOOLS_DEMOS_ORACLE_DEMONSTRATOR_H_
#define EXS2D_TOOLS_DEMOS_ORACLE_DEMONSTRATOR_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/arm_gateway/backends/sim/sim_world.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/oracle.h"

namespace exs2d::demos {

struct SubtaskOutcome {
  // The oracle's action for the subtask on the poses before it: what the demonstration records.
  sim::tasks::OracleAction action;
  std::string arm;       // The arm that placed it (the taker's for a handover).
  bool relayed = false;  // Handed over between the arms.
  // Empty when the object was gripped, placed within 5 mm / 0.05 rad and nothing knocked.
  std::string problems;
};

class OracleDemonstrator final {
 public:
  // `config` is the world's configuration (its arms); `world` and `episode` must outlive the demonstrator.
  OracleDemonstrator(const arm_gateway::sim::SimWorldConfig& config, arm_gateway::sim::SimWorld& world,
                     const sim::tasks::Episode& episode)
      : config_(config), world_(world), episode_(episode) {}

  absl::StatusOr<SubtaskOutcome> RunSubtask(const std::string& subtask_id);

 private:
  using PickPlacePlan = arm_gateway::sim::testing::PickPlacePlan;

  absl::StatusOr<PickPlacePlan> Plan(const std::string& arm, const Eigen::Vector3d& pick, double pick_yaw,
                                     const Eigen::Vector3d& place, double place_yaw);
  std::vector<std::string> ArmsByReach(const sim::tasks::OracleAction& action) const;
  double Radius(const std::string& id) const;
  std::vector<Eigen::Vector2d> RelayCandidates(const std::string& moved_id) const;
  void Relay(const std::string& subtask_id, const std::string& failures, SubtaskOutcome& outcome);
  std::string Execute(const std::string& label, const sim::tasks::OracleAction& action,
                      const std::string& arm, const PickPlacePlan& plan, bool check_place = true);

  const arm_gateway::sim::SimWorldConfig& config_;
  arm_gateway::sim::SimWorld& world_;
  const sim::tasks::Episode& episode_;
};

}  // namespace exs2d::demos

#endif  // EXS2D_TOOLS_DEMOS_ORACLE_DEMONSTRATOR_H_
