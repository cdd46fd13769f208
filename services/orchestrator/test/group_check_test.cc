// SharedObjectCheckPoint: a carried object at the middle of the places, a cloth folded in half by both near
// corners three quarters of the way from the grasps' middle to the places' middle (fold-cloth's geometry:
// the folded cloth's centre lies halfway between the fold line and the far edge).
#include "services/orchestrator/group_check.h"

#include <gtest/gtest.h>

namespace exs2d::orchestrator {
namespace {

TEST(SharedObjectCheckPointTest, ACarriedObjectLiesAtTheMiddleOfThePlaces) {
  const PointXy point =
      SharedObjectCheckPoint({{{0.30, 0.15}, {0.40, 0.20}, false}, {{0.30, -0.15}, {0.40, -0.10}, false}});
  EXPECT_DOUBLE_EQ(point.x_m, 0.40);
  EXPECT_DOUBLE_EQ(point.y_m, 0.05);
}

TEST(SharedObjectCheckPointTest, AClothFoldedInHalfLiesBetweenItsFoldLineAndItsFarEdge) {
  // A 0.22 m cloth centred at x = 0.335: near corners at x = 0.225, far corners at x = 0.445. Folded, it
  // covers x = 0.335..0.445, centred at 0.39.
  const PointXy point =
      SharedObjectCheckPoint({{{0.225, 0.11}, {0.445, 0.11}, true}, {{0.225, -0.11}, {0.445, -0.11}, true}});
  EXPECT_NEAR(point.x_m, 0.39, 1e-12);
  EXPECT_NEAR(point.y_m, 0.0, 1e-12);
}

TEST(SharedObjectCheckPointTest, OnlyAGroupWhoseEveryMemberFoldsIsAFold) {
  const PointXy point =
      SharedObjectCheckPoint({{{0.225, 0.11}, {0.445, 0.11}, true}, {{0.225, -0.11}, {0.445, -0.11}, false}});
  EXPECT_NEAR(point.x_m, 0.445, 1e-12);
}

}  // namespace
}  // namespace exs2d::orchestrator
