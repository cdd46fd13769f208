#include "common/domain_proto/proto_domain.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::domain {
namespace {

using ::testing::HasSubstr;

TEST(ProtoDomainTest, SubtaskDagRoundTrips) {
  Subtask s;
  s.id = "s2";
  s.text = "put the blue block on the red block";
  s.pick = {"block_blue_1", ObjectCategory::kBlock, "blue", "", "blue block"};
  s.target = {"block_red_0", ObjectCategory::kBlock, "red", "", "red block"};
  s.predecessors = {"s1"};
  s.simultaneity_group = "fold";
  auto back = FromProto(ToProto(std::vector<Subtask>{s}), "dag");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->size(), 1u);
  EXPECT_EQ((*back)[0].pick.object_id, "block_blue_1");
  EXPECT_EQ((*back)[0].target.category, ObjectCategory::kBlock);
  EXPECT_EQ((*back)[0].predecessors, std::vector<std::string>{"s1"});
  EXPECT_EQ((*back)[0].simultaneity_group, "fold");
}

TEST(ProtoDomainTest, UnknownCategoryValueNamesTheField) {
  common::v1::SubtaskDag dag;
  dag.add_subtasks()->mutable_target()->set_category(static_cast<common::v1::ObjectCategory>(42));
  auto result = FromProto(dag, "dag");
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("dag.subtasks[0].target.category"));
}

TEST(ProtoDomainTest, SceneObjectsRoundTripAndRejectNonFiniteValues) {
  SceneObject object{"bowl_0", ObjectCategory::kBowl, "green", "", {0.3, -0.2, 0.5}, 0.035, 0.12, 0.12, 0.035,
                     {}};
  SceneDescription scene{{object}, "a green bowl"};
  auto back = FromProto(ToProto(scene), "scene");
  ASSERT_TRUE(back.ok());
  EXPECT_DOUBLE_EQ(back->objects[0].pose.yaw_rad, 0.5);
  EXPECT_EQ(back->text, "a green bowl");
  common::v1::SceneDescription bad = ToProto(scene);
  bad.mutable_objects(0)->mutable_pose()->set_x_m(std::nan(""));
  EXPECT_THAT(FromProto(bad, "scene").status().message(), HasSubstr("scene.objects[0]"));
  EXPECT_FALSE(back->objects[0].opening.has_value());
}

// A bowl's measured opening crosses the wire; one that does not fit the bowl's box is INVALID_ARGUMENT naming
// the field.
TEST(ProtoDomainTest, AContainerOpeningRoundTripsAndIsValidated) {
  SceneObject bowl{"bowl_0", ObjectCategory::kBowl, "green", "", {0.3, -0.2, 0.5}, 0.035, 0.12, 0.12, 0.035,
                   {}};
  bowl.opening = ContainerOpening{0.006, 0.003, 0.035};
  SceneDescription scene{{bowl}, ""};
  auto back = FromProto(ToProto(scene), "scene");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_TRUE(back->objects[0].opening.has_value());
  EXPECT_DOUBLE_EQ(back->objects[0].opening->wall_thickness_m, 0.006);
  EXPECT_DOUBLE_EQ(back->objects[0].opening->floor_height_m, 0.003);
  EXPECT_DOUBLE_EQ(back->objects[0].opening->corner_cut_m, 0.035);
  common::v1::SceneDescription bad = ToProto(scene);
  bad.mutable_objects(0)->mutable_opening()->set_floor_height_m(0.05);  // Above the 3.5 cm rim.
  const absl::Status status = FromProto(bad, "scene").status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("scene.objects[0].opening.floor_height_m"));
}

}  // namespace
}  // namespace exs2d::domain
