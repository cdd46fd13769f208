#include "services/grounding/backends/learned/subtask_vocabulary.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::grounding::learned {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

domain::Subtask Subtask(const std::string& pick_color, domain::ObjectCategory target, const std::string& target_color,
                        const std::string& description = "") {
  domain::Subtask s;
  s.id = "s1";
  s.pick.category = domain::ObjectCategory::kBlock;
  s.pick.color = pick_color;
  s.target.category = target;
  s.target.color = target_color;
  s.target.description = description;
  return s;
}

TEST(SubtaskVocabularyTest, TokensNameEveryStructuredFieldAndTheLocationWord) {
  EXPECT_THAT(SubtaskTokens(Subtask("Red", domain::ObjectCategory::kBowl, "blue", "the left blue bowl")),
              ElementsAre("pick.category=block", "pick.color=red", "target.category=bowl", "target.color=blue",
                          "target.location=left"));
}

TEST(SubtaskVocabularyTest, EncodesKnownTokensAndRefusesAnUntaughtOneByName) {
  const SubtaskVocabulary vocabulary =
      SubtaskVocabulary::Build({Subtask("red", domain::ObjectCategory::kBowl, "red")});
  EXPECT_EQ(vocabulary.size(), 5);  // Four tokens and padding.
  absl::StatusOr<std::vector<int64_t>> ids = vocabulary.Encode(Subtask("red", domain::ObjectCategory::kBowl, "red"));
  ASSERT_TRUE(ids.ok()) << ids.status();
  EXPECT_EQ(ids->size(), static_cast<size_t>(SubtaskVocabulary::kMaxTokens));
  EXPECT_GT((*ids)[3], 0);
  EXPECT_EQ((*ids)[4], 0);
  absl::StatusOr<std::vector<int64_t>> unknown =
      vocabulary.Encode(Subtask("magenta", domain::ObjectCategory::kBowl, "red"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(unknown.status().message(), HasSubstr("pick.color=magenta"));
}

TEST(SubtaskVocabularyTest, MaskGuidedEncodingLeavesUntaughtAttributesToTheDetectionStage) {
  const SubtaskVocabulary vocabulary =
      SubtaskVocabulary::Build({Subtask("red", domain::ObjectCategory::kBowl, "red")});
  std::vector<std::string> untaught;
  absl::StatusOr<std::vector<int64_t>> ids =
      vocabulary.EncodeForMasks(Subtask("pink", domain::ObjectCategory::kBowl, "pink"), untaught);
  ASSERT_TRUE(ids.ok()) << ids.status();
  EXPECT_THAT(untaught, ElementsAre("pick.color=pink", "target.color=pink"));
  EXPECT_GT((*ids)[1], 0);  // Both categories.
  EXPECT_EQ((*ids)[2], 0);
  // A category it never saw is refused even with masks.
  untaught.clear();
  absl::StatusOr<std::vector<int64_t>> zone =
      vocabulary.EncodeForMasks(Subtask("red", domain::ObjectCategory::kZone, "red"), untaught);
  ASSERT_FALSE(zone.ok());
  EXPECT_THAT(zone.status().message(), HasSubstr("target.category=zone"));
}

TEST(SubtaskVocabularyTest, DuplicateAndEmptyTokensAreRefused) {
  EXPECT_FALSE(SubtaskVocabulary::FromTokens({"a", "a"}).ok());
  EXPECT_FALSE(SubtaskVocabulary::FromTokens({""}).ok());
}

}  // namespace
}  // namespace exs2d::grounding::learned
