#include "tools/bench/episode_record.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/test/synthetic_records.h"

namespace exs2d::bench {
namespace {

using ::testing::HasSubstr;
using testing::MakeRecord;

TEST(EpisodeRecordTest, SuccessIsRavensThreshold) {
  EXPECT_TRUE(MakeRecord("dual_optimal", "blocks-in-bowls", 1, 0.99, 3, 3).Success());
  EXPECT_FALSE(MakeRecord("dual_optimal", "blocks-in-bowls", 1, 0.989, 3, 3).Success());
  EpisodeRecord unavailable = MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 3, 3);
  unavailable.reward_available = false;
  EXPECT_FALSE(unavailable.Success());
  EXPECT_EQ(unavailable.FailureReason(), "reward not available");
}

TEST(EpisodeRecordTest, PaperStepsCountAFailureWithItsSingleArmPlan) {
  EXPECT_EQ(MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 3, 3).PaperSteps(), 3u);
  EpisodeRecord failed = MakeRecord("dual_optimal", "blocks-in-bowls", 1, 0.5, 2, 3);
  failed.single_arm_steps = 6;
  EXPECT_EQ(failed.PaperSteps(), 6u);
  EXPECT_DOUBLE_EQ(failed.PartialReward(), 0.5);
  // Never fewer than the rounds it ran; the generated subtask count when the plan is unknown.
  failed.rounds = 9;
  EXPECT_EQ(failed.PaperSteps(), 9u);
  failed.rounds = 2;
  failed.single_arm_steps = 0;
  EXPECT_EQ(failed.PaperSteps(), failed.subtasks_total);
  EpisodeRecord error = failed;
  error.finished = false;
  EXPECT_DOUBLE_EQ(error.PartialReward(), 0.0);
}

TEST(EpisodeRecordTest, FailureReasonPrefersTheMostSpecificCause) {
  EpisodeRecord r = MakeRecord("dual_optimal", "assemble-kit", 1, 0.6, 5, 3);
  r.status = "SUCCEEDED";
  EXPECT_EQ(r.FailureReason(), "reward 0.600 below 0.99");
  r.subtask_failures = {"s3: grasp failed"};
  EXPECT_EQ(r.FailureReason(), "subtask failed: s3: grasp failed");
  r.status = "PARTIAL";
  r.status_message =
      "2 of 3 subtasks done, 1 failed; first cause: s3 (put the red block in the bowl) failed: grasp";
  EXPECT_EQ(r.FailureReason(), "task PARTIAL, first failure: s3: grasp failed");
  r.status = "FAILED";
  r.status_message =
      "0 of 3 subtasks done, 3 not reached; first cause: the round limit (20 rounds) was reached";
  r.subtask_failures.clear();
  EXPECT_EQ(r.FailureReason(),
            "task FAILED: 0 of 3 subtasks done, 3 not reached; first cause: the round limit (20 rounds) was "
            "reached");
  r.finished = false;
  r.error = "UNAVAILABLE: connection refused";
  EXPECT_EQ(r.FailureReason(), "call failed: UNAVAILABLE: connection refused");
  EXPECT_EQ(MakeRecord("dual_optimal", "assemble-kit", 1, 1.0, 3, 3).FailureReason(), "");
}

TEST(EpisodeRecordTest, JsonRoundTripKeepsEveryField) {
  EpisodeRecord r = MakeRecord("no_mask", "symmetric-letters", 1007, 0.75, 4, 3, 2.5);
  r.retries = 2;
  r.fallback_rounds = 1;
  r.fallback_reasons = {"arms collide"};
  r.retry_reasons = {"grasp failed", "object not at target"};
  r.subtask_failures = {"s2: grasp failed"};
  r.client_wall_s = 7.5;
  r.rounds_physical_bound = 5;
  r.rounds_reach_bound = 4;
  r.single_arm_steps = 7;
  r.grounder = "oracle";
  const nlohmann::json json = EpisodeRecordToJson(r);
  EXPECT_EQ(json["paper_steps"], 7);
  EXPECT_EQ(json["success"], false);
  EXPECT_EQ(json["failure_reason"], "task FAILED, first failure: s2: grasp failed");
  EXPECT_DOUBLE_EQ(json["stage_times_s"]["execute"].get<double>(), 4.0);
  absl::StatusOr<EpisodeRecord> back = EpisodeRecordFromJson(json);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->config, "no_mask");
  EXPECT_EQ(back->seed, 1007u);
  EXPECT_EQ(back->rounds, 4u);
  EXPECT_EQ(back->rounds_lower_bound, 3u);
  EXPECT_EQ(back->rounds_physical_bound, 5u);
  EXPECT_EQ(back->rounds_reach_bound, 4u);
  EXPECT_EQ(back->single_arm_steps, 7u);
  EXPECT_EQ(back->grounder, "oracle");
  EXPECT_DOUBLE_EQ(back->cost_m, 2.5);
  EXPECT_EQ(back->retries, 2u);
  EXPECT_EQ(back->fallback_reasons, r.fallback_reasons);
  EXPECT_EQ(back->retry_reasons, r.retry_reasons);
  EXPECT_EQ(back->stage_seconds, r.stage_seconds);
  EXPECT_DOUBLE_EQ(back->client_wall_s, 7.5);
}

TEST(EpisodeRecordTest, MissingOrBadFieldIsInvalidArgumentNamingIt) {
  nlohmann::json json = EpisodeRecordToJson(MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 3, 3));
  json.erase("rounds");
  absl::StatusOr<EpisodeRecord> missing = EpisodeRecordFromJson(json);
  ASSERT_EQ(missing.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(missing.status().message(), HasSubstr("'rounds'"));
  json["rounds"] = "three";
  const absl::Status wrong_type = EpisodeRecordFromJson(json).status();
  EXPECT_THAT(wrong_type.message(), HasSubstr("'rounds'"));
  json["rounds"] = 3;
  json["reward"] = 1.5;
  const absl::Status out_of_range = EpisodeRecordFromJson(json).status();
  EXPECT_THAT(out_of_range.message(), HasSubstr("'reward'"));
  EXPECT_EQ(EpisodeRecordFromJson(nlohmann::json::array()).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(EpisodeRecordTest, ReasonCategoryDropsAddressesNumbersAndSubtaskIds) {
  EXPECT_EQ(
      ReasonCategory("coordinator (127.0.0.1:38457): ready subtask \"s5\" is unreachable: subtask s12: arm "
                     "cannot reach pre-place pose left (0.396, -0.269, 0.143) m yaw 0.79 rad"),
      "coordinator: ready subtask \"s#\" is unreachable: subtask s#: arm cannot reach pre-place pose left "
      "(#, #, #) m yaw # rad");
  EXPECT_EQ(ReasonCategory("reward 0.600 below 0.99"), "reward # below #");
  EXPECT_EQ(ReasonCategory("pro630 arm (left) faulted"), "pro630 arm (left) faulted");
  EXPECT_LE(ReasonCategory(std::string(500, 'x')).size(), 160u);
}

TEST(EpisodeRecordTest, JsonListsReasonsOnceAndShort) {
  EpisodeRecord r = MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 3, 3);
  r.retry_reasons = {"grasp failed", "grasp failed", std::string(400, 'y')};
  const nlohmann::json json = EpisodeRecordToJson(r);
  ASSERT_EQ(json["retry_reasons"].size(), 2u);
  EXPECT_EQ(json["retry_reasons"][1].get<std::string>().size(), kMaxReasonChars);
}

TEST(EpisodeRecordTest, ParseEpisodeLinesNamesTheBadLine) {
  const std::string good =
      EpisodeRecordToJson(MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 3, 3)).dump();
  absl::StatusOr<std::vector<EpisodeRecord>> parsed = ParseEpisodeLines(good + "\n\n" + good + "\n");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->size(), 2u);
  absl::StatusOr<std::vector<EpisodeRecord>> bad = ParseEpisodeLines(good + "\n{not json\n");
  ASSERT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("line 2"));
}

}  // namespace
}  // namespace exs2d::bench
