// PredictPipelinedPlaces: a candidate stacking on a moving object is placed on that object's place.
#include "services/coordinator/motion/pipelined_places.h"

#include <gtest/gtest.h>

namespace exs2d::coordinator {
namespace {

PickPlaceAction Action(std::string id, std::string picks, std::string onto, Eigen::Vector3d place,
                       double yaw) {
  PickPlaceAction action;
  action.subtask_id = std::move(id);
  action.pick_object_id = std::move(picks);
  action.place_target_id = std::move(onto);
  action.pick_position_m = Eigen::Vector3d(0.1, 0.2, 0.04);
  action.place_position_m = place;
  action.place_yaw_rad = yaw;
  action.held_size_m = Eigen::Vector3d(0.04, 0.04, 0.03);
  return action;
}

TEST(PipelinedPlacesTest, ACandidateStackingOnAMovingObjectGoesOnThatObjectsPlace) {
  const std::vector<PickPlaceAction> actions = {
      Action("s1", "block_red", "zone_green", Eigen::Vector3d(0.3, -0.2, 0.03), 0.5),
      // Grounded on block_red where it stands now, not where s1 puts it.
      Action("s2", "block_blue", "block_red", Eigen::Vector3d(0.1, 0.2, 0.07), 0.0)};
  const std::vector<PickPlaceAction> out = PredictPipelinedPlaces(actions, {"s1"});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].place_position_m, actions[0].place_position_m);
  EXPECT_EQ(out[1].subtask_id, "s2");
  EXPECT_NEAR(out[1].place_position_m.x(), 0.3, 1e-12);
  EXPECT_NEAR(out[1].place_position_m.y(), -0.2, 1e-12);
  EXPECT_NEAR(out[1].place_position_m.z(), 0.06, 1e-12);  // s1's release height plus block_red's 3 cm.
  EXPECT_DOUBLE_EQ(out[1].place_yaw_rad, 0.5);
  EXPECT_EQ(out[1].pick_position_m, actions[1].pick_position_m);
}

TEST(PipelinedPlacesTest, ACandidateWithoutAProducerIsDroppedAndReadyActionsStay) {
  const std::vector<PickPlaceAction> actions = {
      Action("s1", "block_red", "zone_green", Eigen::Vector3d(0.3, -0.2, 0.03), 0.0),
      Action("s2", "block_blue", "bowl_blue", Eigen::Vector3d(0.2, 0.1, 0.03), 0.0),
      Action("s3", "block_green", "", Eigen::Vector3d(0.2, 0.1, 0.03), 0.0),
      Action("s4", "block_pink", "zone_pink", Eigen::Vector3d(0.2, 0.1, 0.03), 0.0)};
  const std::vector<PickPlaceAction> out = PredictPipelinedPlaces(actions, {"s1", "s4"});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].subtask_id, "s1");
  EXPECT_EQ(out[1].subtask_id, "s4");
}

}  // namespace
}  // namespace exs2d::coordinator
