#include "services/grounding/object_query.h"

#include <cmath>

#include <gtest/gtest.h>

namespace exs2d::grounding {
namespace {

using domain::ObjectCategory;

const std::vector<std::string> kColors = {"red", "blue", "green"};
const std::vector<std::string> kLabels = {"E", "plus", "square"};

TEST(ObjectQueryTest, ParsesColourAndCategory) {
  const domain::ObjectRef ref = ParseObjectQuery("the red block", kColors, kLabels);
  EXPECT_EQ(ref.category, ObjectCategory::kBlock);
  EXPECT_EQ(ref.color, "red");
  EXPECT_EQ(ref.label, "");
}

TEST(ObjectQueryTest, ParsesHoleWithLabelAndLocation) {
  const domain::ObjectRef ref = ParseObjectQuery("the left E hole", kColors, kLabels);
  EXPECT_EQ(ref.category, ObjectCategory::kKitHole);
  EXPECT_EQ(ref.label, "E");
  EXPECT_EQ(ref.description, "the left E hole");
}

TEST(ObjectQueryTest, LetterWordTakesTheNextLetter) {
  const domain::ObjectRef ref = ParseObjectQuery("blue letter a", kColors, kLabels);
  EXPECT_EQ(ref.category, ObjectCategory::kLetter);
  EXPECT_EQ(ref.label, "A");
  EXPECT_EQ(ref.color, "blue");
}

TEST(ObjectQueryTest, KitHoleBeatsKit) {
  EXPECT_EQ(ParseObjectQuery("kit hole", kColors, kLabels).category, ObjectCategory::kKitHole);
  EXPECT_EQ(ParseObjectQuery("plus shape", kColors, kLabels).label, "plus");
}

TEST(ObjectQueryTest, RefToQueryRoundTrips) {
  domain::ObjectRef ref;
  ref.category = ObjectCategory::kKitHole;
  ref.label = "E";
  EXPECT_EQ(ObjectRefToQuery(ref), "E hole");
  ref = {};
  ref.category = ObjectCategory::kBowl;
  ref.color = "green";
  EXPECT_EQ(ObjectRefToQuery(ref), "green bowl");
  const domain::ObjectRef back = ParseObjectQuery(ObjectRefToQuery(ref), kColors, kLabels);
  EXPECT_EQ(back.category, ref.category);
  EXPECT_EQ(back.color, ref.color);
}

TEST(ObjectQueryTest, EmptyRefsAreInvalid) {
  GroundSubtaskRequest request;
  request.subtask.id = "s1";
  request.subtask.target.color = "red";
  const absl::Status status = ValidateGroundSubtaskRequest(request);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("pick names no object"), std::string::npos);
}

TEST(ObjectQueryTest, ExpiredDeadlineIsDeadlineExceeded) {
  EXPECT_EQ(CheckDeadline(absl::InfinitePast(), "x").code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_TRUE(CheckDeadline(absl::InfiniteFuture(), "x").ok());
}

TEST(ObjectQueryTest, ACancelledCallIsCancelledAtTheNextCheckAndOnlyInItsScope) {
  bool cancelled = false;
  EXPECT_FALSE(CallCancellation::CurrentCallCancelled());
  {
    const CallCancellation call([&cancelled] { return cancelled; });
    EXPECT_TRUE(CheckDeadline(absl::InfiniteFuture(), "detection").ok());
    cancelled = true;
    const absl::Status status = CheckDeadline(absl::InfiniteFuture(), "detection");
    EXPECT_EQ(status.code(), absl::StatusCode::kCancelled);
    EXPECT_EQ(status.message(), "the call was cancelled before detection");
    {
      const CallCancellation inner([] { return false; });  // A nested scope answers for itself...
      EXPECT_TRUE(CheckDeadline(absl::InfiniteFuture(), "x").ok());
    }
    EXPECT_TRUE(CallCancellation::CurrentCallCancelled());  // ... and the outer one is back after it.
    EXPECT_EQ(CheckDeadline(absl::InfinitePast(), "x").code(), absl::StatusCode::kDeadlineExceeded)
        << "a passed deadline is still DEADLINE_EXCEEDED";
  }
  EXPECT_FALSE(CallCancellation::CurrentCallCancelled());
  EXPECT_TRUE(CheckDeadline(absl::InfiniteFuture(), "x").ok());
}

}  // namespace
}  // namespace exs2d::grounding
