#include "services/grounding/backends/classical/classical_grounder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "common/geometry/angles.h"
#include "services/grounding/object_query.h"
#include "services/grounding/test/synthetic_scene.h"

namespace exs2d::grounding {
namespace {

using domain::ObjectCategory;
using ::testing::HasSubstr;
using testing::SyntheticScene;

class ClassicalGrounderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { grounder_ = ClassicalGrounder::Create().value().release(); }
  static void TearDownTestSuite() { delete grounder_; }

  static const domain::SceneObject* Find(const SceneResult& r, ObjectCategory c, const std::string& color,
                                         const std::string& label = "") {
    for (const auto& o : r.scene.objects) {
      if (o.category == c && (color.empty() || o.color == color) && (label.empty() || o.label == label)) return &o;
    }
    return nullptr;
  }

  static GroundSubtaskRequest Request(const Observation& obs, domain::ObjectRef pick, domain::ObjectRef target) {
    GroundSubtaskRequest r;
    r.observation = obs;
    r.workspace = Workspace();
    r.subtask.id = "s1";
    r.subtask.pick = std::move(pick);
    r.subtask.target = std::move(target);
    return r;
  }
  static WorkspaceBounds Workspace() { return testing::DefaultCellWorkspace(); }
  static cv::Point Bin(double x, double y) {
    return HeightmapGeometry::Create(Workspace(), grounder_->pixel_size_m()).value().WorldToBin(x, y);
  }
  static domain::ObjectRef Ref(ObjectCategory c, std::string color, std::string label = "", std::string text = "") {
    domain::ObjectRef r;
    r.category = c;
    r.color = std::move(color);
    r.label = std::move(label);
    r.description = std::move(text);
    return r;
  }

  static ClassicalGrounder* grounder_;
};
ClassicalGrounder* ClassicalGrounderTest::grounder_ = nullptr;

TEST_F(ClassicalGrounderTest, DescribesBlocksBowlsAndZones) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.25, 0.20, 0.3)
      .AddBlock("blue", 0.40, -0.30, -0.2)
      .AddBowl("green", 0.30, -0.05)
      .AddZone("yellow", 0.30, 0.33, 0.2);
  const auto result = grounder_->DescribeScene(scene.Render(), Workspace(), absl::InfiniteFuture());
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->scene.objects.size(), 4u) << result->scene.text;
  const auto* red = Find(*result, ObjectCategory::kBlock, "red");
  ASSERT_NE(red, nullptr) << result->scene.text;
  EXPECT_NEAR(red->pose.x_m, 0.25, 0.004);
  EXPECT_NEAR(red->pose.y_m, 0.20, 0.004);
  EXPECT_NEAR(red->pose.yaw_rad, 0.3, 0.06);
  EXPECT_NEAR(red->top_height_m, 0.04, 0.003);
  const auto* bowl = Find(*result, ObjectCategory::kBowl, "green");
  ASSERT_NE(bowl, nullptr) << result->scene.text;
  EXPECT_NEAR(bowl->pose.x_m, 0.30, 0.005);
  EXPECT_NEAR(bowl->pose.y_m, -0.05, 0.005);
  const auto* zone = Find(*result, ObjectCategory::kZone, "yellow");
  ASSERT_NE(zone, nullptr) << result->scene.text;
  EXPECT_NEAR(zone->pose.x_m, 0.30, 0.005);
  EXPECT_NEAR(zone->pose.yaw_rad, 0.2, 0.05);
  EXPECT_NEAR(zone->size_x_m, 0.12, 0.01);
  EXPECT_THAT(result->scene.text, HasSubstr("red block"));
  EXPECT_EQ(result->masks.size(), result->scene.objects.size());
}

TEST_F(ClassicalGrounderTest, LabelsLettersAndTheirYaw) {
  SyntheticScene scene;
  scene.AddLetter("red", "E", 0.25, -0.2, 0.7).AddLetter("blue", "A", 0.40, 0.0, -1.2).AddLetter("green", "H", 0.30,
                                                                                                     0.25, 0.4);
  const auto result = grounder_->DescribeScene(scene.Render(), Workspace(), absl::InfiniteFuture());
  ASSERT_TRUE(result.ok());
  const auto* e = Find(*result, ObjectCategory::kLetter, "red");
  ASSERT_NE(e, nullptr) << result->scene.text;
  EXPECT_EQ(e->label, "E") << result->scene.text;
  EXPECT_NEAR(e->pose.yaw_rad, 0.7, 0.09);
  EXPECT_NEAR(e->pose.x_m, 0.25, 0.005);
  const auto* a = Find(*result, ObjectCategory::kLetter, "blue");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->label, "A") << result->scene.text;
  const auto* h = Find(*result, ObjectCategory::kLetter, "green");
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(h->label, "H") << result->scene.text;
  // H has a half-turn symmetry, so its yaw is reported modulo pi.
  EXPECT_NEAR(h->pose.yaw_rad, 0.4, 0.09);
}

TEST_F(ClassicalGrounderTest, FindsKitHolesAndPieces) {
  SyntheticScene scene;
  scene.AddKit(0.31, 0.15, 0.1, {"square", "plus", "T", "L", "E"}, {0.0, 0.3, 1.0, -0.5, 2.0})
      .AddKitPiece("red", "E", 0.30, -0.25, 0.4)
      .AddKitPiece("blue", "T", 0.42, -0.12, -0.8);
  const auto result = grounder_->DescribeScene(scene.Render(), Workspace(), absl::InfiniteFuture());
  ASSERT_TRUE(result.ok());
  ASSERT_NE(Find(*result, ObjectCategory::kKit, "brown"), nullptr) << result->scene.text;
  const auto* hole = Find(*result, ObjectCategory::kKitHole, "", "E");
  ASSERT_NE(hole, nullptr) << result->scene.text;
  const auto* piece = Find(*result, ObjectCategory::kKitPiece, "red", "E");
  ASSERT_NE(piece, nullptr) << result->scene.text;
  EXPECT_NEAR(piece->pose.yaw_rad, 0.4, 0.09);
  int holes = 0;
  for (const auto& o : result->scene.objects) holes += o.category == ObjectCategory::kKitHole;
  EXPECT_EQ(holes, 5) << result->scene.text;
}

TEST_F(ClassicalGrounderTest, GroundsBlockIntoBowl) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.25, 0.20, 0.3).AddBowl("blue", 0.35, -0.20).AddBowl("red", 0.35, 0.0);
  const auto result = grounder_->GroundSubtask(
      Request(scene.Render(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue")));
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_NEAR(result->pick.position_m.x(), 0.25, 0.01);
  EXPECT_NEAR(result->pick.position_m.y(), 0.20, 0.01);
  EXPECT_NEAR(result->pick.position_m.z(), 0.04, 0.003);
  EXPECT_NEAR(result->place.position_m.x(), 0.35, 0.01);
  EXPECT_NEAR(result->place.position_m.y(), -0.20, 0.01);
  // Tool tip at release: the bowl floor (4 mm) plus the block's own 4 cm.
  EXPECT_NEAR(result->place.position_m.z(), 0.044, 0.004);
  EXPECT_NEAR(result->object_height_m, 0.04, 0.002);
  EXPECT_NEAR(result->object_size_x_m, 0.04, 0.004);
  EXPECT_GT(result->confidence, 0.5);
  EXPECT_TRUE(result->refined);
}

// A caller that leaves mid-call (the gRPC adapter's CallCancellation reports it) stops the grounding at its
// next stage boundary, CANCELLED, instead of running on for nobody.
TEST_F(ClassicalGrounderTest, ACancelledCallStopsAtItsNextStage) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.27, 0.18, 0.1).AddBowl("blue", 0.36, -0.22);
  const GroundSubtaskRequest request =
      Request(scene.Render(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue"));
  int checks = 0;
  {
    const CallCancellation cancellation(
        [&checks] { return ++checks > 1; });  // Cancelled after the first stage.
    const auto result = grounder_->GroundSubtask(request);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kCancelled) << result.status();
    EXPECT_THAT(std::string(result.status().message()), HasSubstr("the call was cancelled before"));
  }
  EXPECT_EQ(checks, 2) << "it stopped at the first check that saw the cancellation";
  EXPECT_TRUE(grounder_->GroundSubtask(request).ok()) << "outside the call, nothing is cancelled";
}

TEST_F(ClassicalGrounderTest, StacksOnTopOfThePreviousBlock) {
  SyntheticScene scene;
  scene.AddZone("green", 0.30, 0.10, 0.0).AddBlock("red", 0.30, 0.10, 0.2).AddBlock("blue", 0.30, 0.10, 0.25, 0.04);
  scene.AddBlock("yellow", 0.40, -0.20, 0.5);
  const auto result = grounder_->GroundSubtask(
      Request(scene.Render(), Ref(ObjectCategory::kBlock, "yellow"), Ref(ObjectCategory::kBlock, "blue")));
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_NEAR(result->place.position_m.x(), 0.30, 0.006);
  EXPECT_NEAR(result->place.position_m.y(), 0.10, 0.006);
  EXPECT_NEAR(result->place.position_m.z(), 0.08 + 0.04, 0.004);  // Top of the stack + the held block.
  // The yellow block turns by the smallest angle that aligns it with the blue one (modulo 90 degrees).
  EXPECT_NEAR(geometry::WrapAngle(result->place.yaw_rad - 0.25, M_PI / 2), 0.0, 0.08);
  EXPECT_NEAR(std::abs(result->place.yaw_rad - result->pick.yaw_rad),
              std::abs(geometry::WrapAngle(0.25 - 0.5, M_PI / 2)), 0.1);
}

TEST_F(ClassicalGrounderTest, PlacesAPieceInItsHoleWithMatchingYaw) {
  SyntheticScene scene;
  const double kit_yaw = 0.1, hole_yaw = 2.0;
  scene.AddKit(0.31, 0.15, kit_yaw, {"square", "plus", "T", "L", "E"}, {0.0, 0.3, 1.0, -0.5, hole_yaw})
      .AddKitPiece("red", "E", 0.30, -0.25, 0.4);
  const auto result = grounder_->GroundSubtask(
      Request(scene.Render(), Ref(ObjectCategory::kKitPiece, "red", "E"), Ref(ObjectCategory::kKitHole, "", "E")));
  ASSERT_TRUE(result.ok()) << result.status();
  // Where the piece's origin ends up: rotate about the suction point by (place - pick) yaw.
  const double delta = result->place.yaw_rad - result->pick.yaw_rad;
  const Eigen::Vector2d suction = result->pick.position_m.head<2>();
  const Eigen::Vector2d origin(0.30, -0.25);
  const Eigen::Vector2d moved = result->place.position_m.head<2>() + Eigen::Rotation2Dd(delta) * (origin - suction);
  const Eigen::Vector2d hole = Eigen::Vector2d(0.31, 0.15) + Eigen::Rotation2Dd(kit_yaw) * Eigen::Vector2d(0.045, -0.045);
  EXPECT_LT((moved - hole).norm(), 0.01);
  EXPECT_NEAR(geometry::WrapAngle(0.4 + delta - (kit_yaw + hole_yaw), 2 * M_PI), 0.0, 15 * M_PI / 180);
}

TEST_F(ClassicalGrounderTest, MissingObjectIsNotFoundAndSaysWhatWasSeen) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.25, 0.20, 0.3).AddBowl("blue", 0.35, -0.20);
  const auto result = grounder_->GroundSubtask(
      Request(scene.Render(), Ref(ObjectCategory::kBlock, "green"), Ref(ObjectCategory::kBowl, "blue")));
  EXPECT_EQ(result.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(result.status().message(), HasSubstr("color=green"));
  EXPECT_THAT(result.status().message(), HasSubstr("block_red_0"));
  const auto no_target = grounder_->GroundSubtask(
      Request(scene.Render(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kZone, "pink")));
  EXPECT_EQ(no_target.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(no_target.status().message(), HasSubstr("place target"));
}

TEST_F(ClassicalGrounderTest, PrefersTheBlockNotAlreadyInABowl) {
  SyntheticScene scene;
  scene.AddBowl("blue", 0.35, -0.20).AddBlock("red", 0.35, -0.20, 0.0, 0.004).AddBlock("red", 0.25, 0.25, 0.0);
  scene.AddBowl("blue", 0.35, 0.10);
  const auto result = grounder_->GroundSubtask(
      Request(scene.Render(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue")));
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_NEAR(result->pick.position_m.y(), 0.25, 0.01);
  EXPECT_NEAR(result->place.position_m.y(), 0.10, 0.01);  // The empty bowl.
}

TEST_F(ClassicalGrounderTest, DetectAndSegmentAgree) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.25, 0.20, 0.3).AddBowl("blue", 0.35, -0.20);
  const Observation obs = scene.Render();
  const auto detections = grounder_->Detect(obs, Workspace(), {"red block", "blue bowl", "pink zone"}, absl::InfiniteFuture());
  ASSERT_TRUE(detections.ok());
  ASSERT_EQ(detections->size(), 2u);
  EXPECT_EQ((*detections)[0].query, "red block");
  EXPECT_NEAR((*detections)[0].center_xy_m.x(), 0.25, 0.006);
  const auto mask = grounder_->Segment(obs, Workspace(), (*detections)[1].box_px, absl::InfiniteFuture());
  ASSERT_TRUE(mask.ok());
  EXPECT_EQ(mask->mask.at<uint8_t>(Bin(0.35, -0.20)), 255);
  EXPECT_EQ(mask->mask.at<uint8_t>(Bin(0.25, 0.20)), 0);
  EXPECT_EQ(mask->object_id, (*detections)[1].object_id);
  EXPECT_GT(mask->score, 0.5);
}

TEST_F(ClassicalGrounderTest, ParsesAnObservationOncePerWorkspace) {
  ClassicalConfig config;
  config.scene_cache_capacity = 2;
  auto grounder = ClassicalGrounder::Create(config).value();
  SyntheticScene scene;
  scene.AddBlock("red", 0.25, 0.20, 0.3).AddBowl("blue", 0.35, -0.20);
  const Observation obs = scene.Render();
  ASSERT_TRUE(grounder->DescribeScene(obs, Workspace(), absl::InfiniteFuture()).ok());
  auto first = grounder->ParseScene(obs, Workspace());
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(grounder->cache().hits(), 1);
  // A copy of the same pixels hits too; a changed pixel or another workspace does not.
  Observation copy = obs;
  copy.color_rgb8 = obs.color_rgb8.clone();
  EXPECT_EQ(grounder->ParseScene(copy, Workspace()).value().get(), first->get());
  copy.color_rgb8.at<cv::Vec3b>(0, 0)[0] ^= 1;
  EXPECT_NE(grounder->ParseScene(copy, Workspace()).value().get(), first->get());
  WorkspaceBounds half = Workspace();
  half.y_max_m = 0.0;
  auto other = grounder->ParseScene(obs, half);
  ASSERT_TRUE(other.ok());
  EXPECT_EQ((*other)->heightmap.geometry.rows(), 144);
  EXPECT_EQ(grounder->cache().hits(), 2);
}

TEST_F(ClassicalGrounderTest, TheWorkspaceComesWithEachRequest) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.25, 0.20, 0.3).AddBlock("blue", 0.25, -0.20, 0.3);
  WorkspaceBounds left = Workspace();
  left.y_min_m = 0.0;  // Only the y >= 0 half: the blue block is outside.
  const auto result = grounder_->DescribeScene(scene.Render(), left, absl::InfiniteFuture());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->scene.objects.size(), 1u) << result->scene.text;
  EXPECT_EQ(result->scene.objects[0].color, "red");
  EXPECT_NEAR(result->scene.objects[0].pose.y_m, 0.20, 0.004);
  EXPECT_EQ(result->masks[0].rows, 144);

  WorkspaceBounds bad = Workspace();
  bad.x_max_m = bad.x_min_m;
  const auto invalid = grounder_->DescribeScene(scene.Render(), bad, absl::InfiniteFuture());
  EXPECT_EQ(invalid.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(invalid.status().message(), HasSubstr("workspace"));
  WorkspaceBounds huge = Workspace();
  huge.x_max_m = 100.0;
  EXPECT_EQ(grounder_->DescribeScene(scene.Render(), huge, absl::InfiniteFuture()).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(ClassicalGrounderTest, ExpiredDeadlineIsDeadlineExceeded) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.25, 0.20, 0.3);
  EXPECT_EQ(grounder_->DescribeScene(scene.Render(), Workspace(), absl::InfinitePast()).status().code(),
            absl::StatusCode::kDeadlineExceeded);
}

}  // namespace
}  // namespace exs2d::grounding
