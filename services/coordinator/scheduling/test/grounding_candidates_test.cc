// FindGroundingCandidates: the ready set and the pipelining candidates one step behind it.
#include "services/coordinator/scheduling/grounding_candidates.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::coordinator {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

domain::Subtask Subtask(std::string id, std::vector<std::string> predecessors) {
  domain::Subtask s;
  s.id = std::move(id);
  s.predecessors = std::move(predecessors);
  return s;
}

// A stack a → b → c beside an independent d, and e waiting on both a and d.
std::vector<domain::Subtask> Dag() {
  return {Subtask("a", {}), Subtask("b", {"a"}), Subtask("c", {"b"}), Subtask("d", {}),
          Subtask("e", {"a", "d"})};
}

TEST(GroundingCandidatesTest, ReadyAndOneStepBehindInDagOrder) {
  absl::StatusOr<GroundingCandidates> found = FindGroundingCandidates(Dag(), {});
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_THAT(found->ready, ElementsAre("a", "d"));
  // b waits only on ready a; c waits on b (not ready); e waits on two ready subtasks: not pipelined.
  EXPECT_THAT(found->candidates, ElementsAre("a", "b", "d"));
}

TEST(GroundingCandidatesTest, DoneSubtasksMoveTheFrontier) {
  absl::StatusOr<GroundingCandidates> found = FindGroundingCandidates(Dag(), {"a", "d"});
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_THAT(found->ready, ElementsAre("b", "e"));
  EXPECT_THAT(found->candidates, ElementsAre("b", "c", "e"));
}

TEST(GroundingCandidatesTest, AFailedSubtaskIsNeitherReadyNorCandidateAndBlocksWhatFollows) {
  absl::StatusOr<GroundingCandidates> found = FindGroundingCandidates(Dag(), {}, {"a"});
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_THAT(found->ready, ElementsAre("d"));
  EXPECT_THAT(found->candidates, ElementsAre("d"));
}

TEST(GroundingCandidatesTest, UnknownIdsAreRejectedNamingTheField) {
  absl::StatusOr<GroundingCandidates> done = FindGroundingCandidates(Dag(), {"x"});
  EXPECT_TRUE(absl::IsInvalidArgument(done.status()));
  EXPECT_THAT(std::string(done.status().message()), HasSubstr("done_subtask_ids"));
  absl::StatusOr<GroundingCandidates> failed = FindGroundingCandidates(Dag(), {}, {"y"});
  EXPECT_TRUE(absl::IsInvalidArgument(failed.status()));
  EXPECT_THAT(std::string(failed.status().message()), HasSubstr("failed_subtask_ids"));
}

TEST(GroundingCandidatesTest, ACyclicDagIsRejected) {
  EXPECT_TRUE(absl::IsInvalidArgument(
      FindGroundingCandidates({Subtask("a", {"b"}), Subtask("b", {"a"})}, {}).status()));
}

}  // namespace
}  // namespace exs2d::coordinator
