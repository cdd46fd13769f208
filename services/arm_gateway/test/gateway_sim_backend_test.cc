// The `sim` backend behind arm_backend.h: fault injection as the orchestrator's "a faulted arm is dropped"
// test uses it (sim.fault_injection.arm = right, after_rounds = 1), and arm states read while a round runs.
#include "services/arm_gateway/backends/sim/gateway_sim_backend.h"

#include <atomic>
#include <map>
#include <memory>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "common/cell/cell_config.h"
#include "common/cell/workspace_bounds_of.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/sim/sim_cell_config.h"

namespace exs2d::arm_gateway::sim {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<GatewaySimBackend> MakeBackend(const std::string& fault_arm, int after_rounds) {
  absl::StatusOr<cell::CellConfig> cell = cell::LoadCellConfigFile("deploy/cells/sim_default.yaml");
  EXPECT_TRUE(cell.ok()) << cell.status();
  if (!cell.ok()) return nullptr;
  absl::StatusOr<SimWorldConfig> config = SimWorldConfigFromCell(*cell);
  EXPECT_TRUE(config.ok()) << config.status();
  if (!config.ok()) return nullptr;
  config->fault_injection.arm = fault_arm;
  config->fault_injection.after_rounds = after_rounds;
  auto backend = GatewaySimBackend::Create(*config, cell::BoundsOf(cell->workspace));
  EXPECT_TRUE(backend.ok()) << backend.status();
  return backend.ok() ? *std::move(backend) : nullptr;
}

const ArmStatus* Find(const std::vector<ArmStatus>& arms, const std::string& name) {
  for (const ArmStatus& arm : arms) {
    if (arm.name == name) return &arm;
  }
  return nullptr;
}

// A round moving each listed arm's J1 by +0.3 rad over 1 s from where it is.
arm_gateway::RoundCommand Nudge(ArmBackend& backend, const std::vector<std::string>& names) {
  arm_gateway::RoundCommand command;
  auto states = backend.GetArmStates();
  EXPECT_TRUE(states.ok());
  for (const std::string& name : names) {
    const ArmStatus* state = Find(*states, name);
    ArmMotion motion;
    motion.arm = name;
    Eigen::VectorXd goal = state->joint_positions_rad;
    goal[0] += 0.3;
    motion.waypoints = {{0.0, state->joint_positions_rad}, {1.0, goal}};
    command.arms.push_back(motion);
  }
  return command;
}

TEST(GatewaySimBackendTest, InjectedFaultFaultsTheArmInItsRoundAndPersistsUntilTheWorldIsReset) {
  auto backend = MakeBackend("right", 1);
  ASSERT_NE(backend, nullptr);
  ASSERT_TRUE(backend->ResetEpisode("stack-blocks-in-zone", 3, false).ok());
  std::atomic<bool> cancel{false};
  auto first = backend->ExecuteRound(Nudge(*backend, {"left", "right"}), cancel, {});
  ASSERT_TRUE(first.ok()) << first.status();
  for (const ArmRoundResult& arm : first->arms) EXPECT_EQ(arm.outcome, ArmOutcome::kCompleted) << arm.arm;

  // Round 2: the right arm faults partway; the left one completes its part.
  bool saw_right_moving = false;
  auto second = backend->ExecuteRound(Nudge(*backend, {"left", "right"}), cancel, [&](const arm_gateway::RoundProgress& p) {
    const ArmStatus* right = Find(p.arms, "right");
    saw_right_moving |= right != nullptr && right->moving;
  });
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_TRUE(saw_right_moving);
  ASSERT_EQ(second->arms.size(), 2u);
  for (const ArmRoundResult& arm : second->arms) {
    if (arm.arm == "right") {
      EXPECT_EQ(arm.outcome, ArmOutcome::kFaulted);
      EXPECT_THAT(arm.reason, HasSubstr("injected fault"));
      EXPECT_TRUE(arm.final_state.faulted);
    } else {
      EXPECT_EQ(arm.outcome, ArmOutcome::kCompleted);
      EXPECT_FALSE(arm.final_state.faulted);
    }
  }
  auto states = backend->GetArmStates();
  ASSERT_TRUE(states.ok());
  EXPECT_TRUE(Find(*states, "right")->faulted);
  EXPECT_THAT(Find(*states, "right")->fault_reason, HasSubstr("injected fault"));
  EXPECT_FALSE(Find(*states, "left")->faulted);
  EXPECT_EQ(backend->ResetFault("right").code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(backend->ExecuteRound(Nudge(*backend, {"right"}), cancel, {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
  auto left_only = backend->ExecuteRound(Nudge(*backend, {"left"}), cancel, {});
  ASSERT_TRUE(left_only.ok()) << left_only.status();

  // A new episode clears it; the fault fires again after one completed round of that episode.
  ASSERT_TRUE(backend->ResetEpisode("stack-blocks-in-zone", 4, false).ok());
  states = backend->GetArmStates();
  ASSERT_TRUE(states.ok());
  EXPECT_FALSE(Find(*states, "right")->faulted);
  EXPECT_TRUE(backend->ResetFault("").ok());
  auto again = backend->ExecuteRound(Nudge(*backend, {"right"}), cancel, {});
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->arms[1].outcome, ArmOutcome::kCompleted);
}

TEST(GatewaySimBackendTest, NoFaultWithoutInjection) {
  auto backend = MakeBackend("", 0);
  ASSERT_NE(backend, nullptr);
  std::atomic<bool> cancel{false};
  for (int round = 0; round < 3; ++round) {
    auto result = backend->ExecuteRound(Nudge(*backend, {"left", "right"}), cancel, {});
    ASSERT_TRUE(result.ok()) << result.status();
    for (const ArmRoundResult& arm : result->arms) EXPECT_EQ(arm.outcome, ArmOutcome::kCompleted) << arm.arm;
  }
}

TEST(GatewaySimBackendTest, TheTruthOfEachTrayHandleIsItsOwnGrasp) {
  // Both subtasks of carry-tray-to-stand pick the tray and place it on the stand: the oracle's answer for
  // each is the handle its text names (the two grasps lie apart), whatever the generated ids.
  std::unique_ptr<GatewaySimBackend> backend = MakeBackend("", 0);
  ASSERT_NE(backend, nullptr);
  absl::StatusOr<EpisodeInfo> episode =
      backend->ResetEpisode("carry-tray-to-stand", 1000, /*eval_split=*/true);
  ASSERT_TRUE(episode.ok()) << episode.status();
  ASSERT_EQ(episode->ground_truth.size(), 2u);
  std::vector<WorldTruth> truths;
  for (const char* side : {"right", "left"}) {  // The generator's order need not be the truth's.
    const domain::Subtask* truth = nullptr;
    for (const domain::Subtask& t : episode->ground_truth) {
      if (absl::StrContains(t.text, side)) truth = &t;
    }
    ASSERT_NE(truth, nullptr) << side;
    domain::Subtask asked = *truth;
    asked.id = absl::StrCat("generated_", side);
    asked.text = absl::StrCat("put the ", side, " handle of the tray on the stand");
    absl::StatusOr<WorldTruth> answer = backend->GetTruth(&asked);
    ASSERT_TRUE(answer.ok()) << answer.status();
    ASSERT_TRUE(answer->has_action);
    EXPECT_EQ(answer->action.subtask_id, truth->id) << side;
    truths.push_back(*answer);
  }
  EXPECT_GT((truths[0].action.pick_position_m - truths[1].action.pick_position_m).norm(), 0.1);
}

TEST(GatewaySimBackendTest, TheTruthOfEachClothCornerIsItsOwnFold) {
  // Both subtasks of fold-cloth pick the cloth and lay it onto itself: the oracle's answer for each is the
  // fold of the corner its text names (near left onto far left at the larger y), whatever the generated ids.
  std::unique_ptr<GatewaySimBackend> backend = MakeBackend("", 0);
  ASSERT_NE(backend, nullptr);
  absl::StatusOr<EpisodeInfo> episode = backend->ResetEpisode("fold-cloth", 1000, /*eval_split=*/true);
  ASSERT_TRUE(episode.ok()) << episode.status();
  ASSERT_EQ(episode->ground_truth.size(), 2u);
  std::map<std::string, WorldTruth> truths;
  for (const char* side : {"right", "left"}) {  // The generator's order need not be the truth's.
    const domain::Subtask* truth = nullptr;
    for (const domain::Subtask& t : episode->ground_truth) {
      if (absl::StrContains(t.text, side)) truth = &t;
    }
    ASSERT_NE(truth, nullptr) << side;
    domain::Subtask asked = *truth;
    asked.id = absl::StrCat("generated_", side);
    asked.text = absl::StrCat("fold the near ", side, " corner of the cloth onto its far ", side, " corner");
    absl::StatusOr<WorldTruth> answer = backend->GetTruth(&asked);
    ASSERT_TRUE(answer.ok()) << answer.status();
    ASSERT_TRUE(answer->has_action);
    EXPECT_EQ(answer->action.subtask_id, truth->id) << side;
    EXPECT_EQ(answer->action.target_object_id, answer->action.object_id) << side << ": laid onto itself";
    EXPECT_GT(answer->action.place_position_m.x() - answer->action.pick_position_m.x(), 0.2) << side;
    truths[side] = *answer;
  }
  EXPECT_GT(truths["left"].action.pick_position_m.y() - truths["right"].action.pick_position_m.y(), 0.2);
}

}  // namespace
}  // namespace exs2d::arm_gateway::sim
