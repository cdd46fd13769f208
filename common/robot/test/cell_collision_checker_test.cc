#include "common/robot/cell_collision_checker.h"

#include <cmath>
#include <random>
#include <thread>

#include "absl/strings/match.h"
#include "common/robot/arm_collision_model.h"
#include "common/robot/inverse_kinematics.h"
#include "common/robot/pose_utils.h"
#include "common/robot/test/test_paths.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::robot {
namespace {

using ::testing::AnyOf;
using ::testing::Field;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kDeg = M_PI / 180.0;

Eigen::VectorXd Degrees(std::initializer_list<double> values) {
  Eigen::VectorXd q(values.size());
  int i = 0;
  for (double v : values) q[i++] = v * kDeg;
  return q;
}

Eigen::VectorXd Concat(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Eigen::VectorXd out(a.size() + b.size());
  out << a, b;
  return out;
}

BoxObstacle Table() {
  BoxObstacle table;
  table.name = "table";
  table.pose_in_world.translation() = Eigen::Vector3d(0.2, 0.0, -0.025);
  table.size_m = Eigen::Vector3d(1.1, 1.4, 0.05);
  return table;
}

class CellCollisionCheckerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto robot = RobotModel::CreateFromUrdfFile(testing::Pro630UrdfPath(), RobotModelOptions{});
    ASSERT_TRUE(robot.ok()) << robot.status();
    robot_ = std::move(robot).value();
    auto arm = ArmCollisionModel::Create(robot_);
    ASSERT_TRUE(arm.ok()) << arm.status();
    arm_ = std::move(arm).value();
  }

  // The default cell: left at y = +0.25, right at y = -0.25, both facing +x.
  std::unique_ptr<CellCollisionChecker> MakeDualArm(double half_spacing_m, std::vector<BoxObstacle> boxes,
                                                    std::optional<HeldObject> left_held = std::nullopt,
                                                    const CollisionCheckerOptions& options = {}) {
    std::vector<ArmPlacement> arms;
    arms.push_back({"left", arm_, MakePoseXyzYaw(Eigen::Vector3d(0, half_spacing_m, 0), 0.0), left_held});
    arms.push_back({"right", arm_, MakePoseXyzYaw(Eigen::Vector3d(0, -half_spacing_m, 0), 0.0), std::nullopt});
    auto checker = CellCollisionChecker::Create(std::move(arms), std::move(boxes), options);
    EXPECT_TRUE(checker.ok()) << checker.status();
    return checker.ok() ? std::move(checker).value() : nullptr;
  }

  Eigen::VectorXd RandomJoints(std::mt19937* generator) const {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) {
      q[i] = std::uniform_real_distribution<double>(robot_->joints()[i].lower, robot_->joints()[i].upper)(*generator);
    }
    return q;
  }

  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const ArmCollisionModel> arm_;
  const Eigen::VectorXd home_ = Degrees({0, -90, 90, -90, -90, 0});
};

TEST_F(CellCollisionCheckerTest, SelfPairsSkipAdjacentBodies) {
  ASSERT_FALSE(arm_->self_pairs().empty());
  for (const auto& [i, j] : arm_->self_pairs()) {
    EXPECT_GT(std::abs(arm_->shapes()[i].body - arm_->shapes()[j].body), 1)
        << arm_->shapes()[i].link_name << " vs " << arm_->shapes()[j].link_name;
  }
}

TEST_F(CellCollisionCheckerTest, ReferencePosesOfTheDefaultCellAreFree) {
  auto checker = MakeDualArm(0.25, {Table()});
  ASSERT_NE(checker, nullptr);
  EXPECT_EQ(checker->total_dof(), 12);
  EXPECT_EQ(checker->joint_offset(1), 6);
  for (const Eigen::VectorXd& q : {home_, Degrees({0, -90, 0, -90, 0, 0}), Degrees({0, 0, 0, 0, 0, 0})}) {
    const Eigen::VectorXd state = Concat(q, q);
    EXPECT_TRUE(checker->IsCollisionFree(state));
    absl::StatusOr<CollisionReport> report = checker->Check(state);
    ASSERT_TRUE(report.ok()) << report.status();
    EXPECT_FALSE(report->in_collision()) << report->contacts[0].body_a << " vs " << report->contacts[0].body_b;
    absl::StatusOr<double> distance = checker->MinimumDistance(state);
    ASSERT_TRUE(distance.ok());
    EXPECT_GT(*distance, 0.0);
  }
}

TEST_F(CellCollisionCheckerTest, OverlappingArmsCollide) {
  // Bases 0.1 m apart: the upper arms intersect whatever the pose.
  auto checker = MakeDualArm(0.05, {});
  ASSERT_NE(checker, nullptr);
  const Eigen::VectorXd state = Concat(home_, home_);
  EXPECT_FALSE(checker->IsCollisionFree(state));
  absl::StatusOr<CollisionReport> report = checker->Check(state);
  ASSERT_TRUE(report.ok());
  ASSERT_TRUE(report->in_collision());
  bool arm_arm = false;
  for (const CollisionContact& contact : report->contacts) {
    if (absl::string_view(contact.body_a).substr(0, 5) == "left/" &&
        absl::string_view(contact.body_b).substr(0, 6) == "right/") {
      arm_arm = true;
    }
  }
  EXPECT_TRUE(arm_arm);
  EXPECT_EQ(*checker->MinimumDistance(state), 0.0);
}

TEST_F(CellCollisionCheckerTest, ArmsReachingIntoEachOtherCollideAndApartDoNot) {
  // Left arm turned toward the right arm (J1 = -90 deg: stretched along -y), right arm turned toward left.
  const Eigen::VectorXd left = Degrees({-90, 0, 0, 0, 0, 0});
  const Eigen::VectorXd right = Degrees({90, 0, 0, 0, 0, 0});
  auto close = MakeDualArm(0.25, {});
  ASSERT_NE(close, nullptr);
  EXPECT_FALSE(close->IsCollisionFree(Concat(left, right)));
  // Two meters apart nothing of one arm can reach the other: random poses never collide arm-to-arm.
  CollisionCheckerOptions arm_arm_only;
  arm_arm_only.check_self = false;
  arm_arm_only.check_environment = false;
  auto apart = MakeDualArm(1.0, {}, std::nullopt, arm_arm_only);
  ASSERT_NE(apart, nullptr);
  EXPECT_TRUE(apart->IsCollisionFree(Concat(left, right)));
  std::mt19937 generator(3);
  for (int trial = 0; trial < 500; ++trial) {
    EXPECT_TRUE(apart->IsCollisionFree(Concat(RandomJoints(&generator), RandomJoints(&generator))));
  }
}

TEST_F(CellCollisionCheckerTest, ArmThroughTheTableCollides) {
  auto checker = MakeDualArm(0.25, {Table()});
  ASSERT_NE(checker, nullptr);
  // J2 = +60 deg swings the upper arm 60 deg below horizontal: the elbow ends below the table top.
  const Eigen::VectorXd state = Concat(Degrees({0, 60, 0, 0, 0, 0}), home_);
  EXPECT_FALSE(checker->IsCollisionFree(state));
  absl::StatusOr<CollisionReport> report = checker->Check(state);
  ASSERT_TRUE(report.ok());
  EXPECT_THAT(report->contacts,
              ::testing::Contains(::testing::AllOf(Field(&CollisionContact::body_a, StartsWith("left/")),
                                                   Field(&CollisionContact::body_b, "table"))));
  // Without the table only the self-collision remains (upper arm into the base column).
  auto no_table = MakeDualArm(0.25, {});
  ASSERT_NE(no_table, nullptr);
  absl::StatusOr<CollisionReport> without = no_table->Check(state);
  ASSERT_TRUE(without.ok());
  for (const CollisionContact& contact : without->contacts) EXPECT_NE(contact.body_b, "table");
}

TEST_F(CellCollisionCheckerTest, BaseStandingOnTheTableIsNotACollision) {
  BoxObstacle thick_table = Table();
  thick_table.pose_in_world.translation().z() = -0.02;  // Top 5 mm above the base plane.
  thick_table.size_m.z() = 0.05;
  auto checker = MakeDualArm(0.25, {thick_table});
  ASSERT_NE(checker, nullptr);
  EXPECT_TRUE(checker->IsCollisionFree(Concat(home_, home_)));
}

TEST_F(CellCollisionCheckerTest, HeldBoxMovesWithTheTool) {
  auto ik = InverseKinematics::Create(robot_);
  ASSERT_TRUE(ik.ok());
  // Left arm holds its tool tip 0.10 m above the table at (0.35, 0.25) world = (0.35, 0, 0.10) in its base.
  absl::StatusOr<Eigen::VectorXd> q_left =
      (*ik)->Solve(TopDownToolPose(Eigen::Vector3d(0.35, 0.0, 0.10), 0.0), home_);
  ASSERT_TRUE(q_left.ok()) << q_left.status();
  const Eigen::VectorXd state = Concat(*q_left, home_);

  BoxObstacle block;
  block.name = "block";
  block.pose_in_world.translation() = Eigen::Vector3d(0.35, 0.25, 0.025);
  block.size_m = Eigen::Vector3d(0.05, 0.05, 0.05);  // Top at z = 0.05.

  auto empty_handed = MakeDualArm(0.25, {Table(), block});
  ASSERT_NE(empty_handed, nullptr);
  EXPECT_TRUE(empty_handed->IsCollisionFree(state));

  // A 3 cm cube under the cup ends at z = 0.07: still clear of the block.
  auto small = MakeDualArm(0.25, {Table(), block}, HeldObject::BelowTool(Eigen::Vector3d(0.03, 0.03, 0.03), 0.0, "cube"));
  ASSERT_NE(small, nullptr);
  EXPECT_TRUE(small->IsCollisionFree(state));

  // A 6 cm tall box ends at z = 0.04: it hits the block (and not the table).
  auto tall = MakeDualArm(0.25, {Table(), block}, HeldObject::BelowTool(Eigen::Vector3d(0.03, 0.03, 0.06), 0.0, "tall"));
  ASSERT_NE(tall, nullptr);
  absl::StatusOr<CollisionReport> report = tall->Check(state);
  ASSERT_TRUE(report.ok());
  ASSERT_EQ(report->contacts.size(), 1u);
  EXPECT_EQ(report->contacts[0].body_a, "left/held:tall");
  EXPECT_EQ(report->contacts[0].body_b, "block");

  // The held box also collides with the other arm: put the right arm's tool where the box hangs.
  absl::StatusOr<Eigen::VectorXd> q_right =
      (*ik)->Solve(TopDownToolPose(Eigen::Vector3d(0.35, 0.5, 0.07), 0.0), home_);
  ASSERT_TRUE(q_right.ok()) << q_right.status();
  auto arm_check = MakeDualArm(0.25, {}, HeldObject::BelowTool(Eigen::Vector3d(0.03, 0.03, 0.06), 0.0, "tall"));
  ASSERT_NE(arm_check, nullptr);
  absl::StatusOr<CollisionReport> with_arm = arm_check->Check(Concat(*q_left, *q_right));
  ASSERT_TRUE(with_arm.ok());
  EXPECT_THAT(with_arm->contacts, ::testing::Contains(::testing::AllOf(
                                      Field(&CollisionContact::body_a, "left/held:tall"),
                                      Field(&CollisionContact::body_b, StartsWith("right/")))));
}

TEST_F(CellCollisionCheckerTest, FoldedWristSelfCollides) {
  auto checker = MakeDualArm(0.25, {});
  ASSERT_NE(checker, nullptr);
  // From HOME, J4 = +45 deg swings the wrist back under the forearm; J5 = -135 deg points the tool into it.
  const Eigen::VectorXd folded = Degrees({0, -90, 90, 45, -135, 0});
  absl::StatusOr<CollisionReport> report = checker->Check(Concat(folded, home_));
  ASSERT_TRUE(report.ok());
  ASSERT_TRUE(report->in_collision());
  for (const CollisionContact& contact : report->contacts) {
    EXPECT_EQ(contact.body_a, "left/link3");
    EXPECT_THAT(contact.body_b, AnyOf("left/link5", "left/suction_tool"));
  }
  CollisionCheckerOptions no_self;
  no_self.check_self = false;
  auto without_self = MakeDualArm(0.25, {}, std::nullopt, no_self);
  ASSERT_NE(without_self, nullptr);
  EXPECT_TRUE(without_self->IsCollisionFree(Concat(folded, home_)));
}

TEST_F(CellCollisionCheckerTest, FastPathAgreesWithFullCheckAndDistance) {
  std::vector<BoxObstacle> boxes = {Table()};
  std::mt19937 generator(17);
  for (int i = 0; i < 20; ++i) {
    BoxObstacle block;
    block.name = "block_" + std::to_string(i);
    block.pose_in_world.translation() =
        Eigen::Vector3d(std::uniform_real_distribution<double>(0.14, 0.49)(generator),
                        std::uniform_real_distribution<double>(-0.45, 0.45)(generator), 0.02);
    block.pose_in_world.linear() =
        Eigen::AngleAxisd(std::uniform_real_distribution<double>(0, M_PI)(generator), Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    block.size_m = Eigen::Vector3d(0.04, 0.04, 0.04);
    boxes.push_back(block);
  }
  auto checker = MakeDualArm(0.25, boxes, HeldObject::BelowTool(Eigen::Vector3d(0.04, 0.04, 0.04)));
  ASSERT_NE(checker, nullptr);
  int free = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::VectorXd state = Concat(RandomJoints(&generator), RandomJoints(&generator));
    const bool fast = checker->IsCollisionFree(state);
    absl::StatusOr<CollisionReport> report = checker->Check(state);
    ASSERT_TRUE(report.ok());
    EXPECT_EQ(fast, !report->in_collision()) << "trial " << trial;
    absl::StatusOr<double> distance = checker->MinimumDistance(state);
    ASSERT_TRUE(distance.ok());
    // Independent narrow phases (culling + FCL collide vs FCL distance): agree except at grazing contact.
    if (*distance > 1e-4) {
      EXPECT_TRUE(fast) << "trial " << trial << " distance " << *distance;
    }
    if (!fast) {
      EXPECT_LT(*distance, 1e-4) << "trial " << trial;
    }
    free += fast;
  }
  // Random joint states in a cluttered cell: both outcomes must be exercised.
  EXPECT_GT(free, 100);
  EXPECT_LT(free, 1900);
}

TEST_F(CellCollisionCheckerTest, PaddingTurnsANearMissIntoACollision) {
  ArmCollisionOptions padded_options;
  padded_options.padding_m = 0.05;
  auto padded = ArmCollisionModel::Create(robot_, padded_options);
  ASSERT_TRUE(padded.ok());
  std::shared_ptr<const ArmCollisionModel> padded_arm = std::move(padded).value();
  // Bases 1.2 m apart, arms stretched toward each other: a few centimetres between their forearms.
  auto make = [&](std::shared_ptr<const ArmCollisionModel> model) {
    std::vector<ArmPlacement> arms;
    arms.push_back({"left", model, MakePoseXyzYaw(Eigen::Vector3d(0, 0.6, 0), 0.0), std::nullopt});
    arms.push_back({"right", model, MakePoseXyzYaw(Eigen::Vector3d(0, -0.6, 0), 0.0), std::nullopt});
    return CellCollisionChecker::Create(std::move(arms), {});
  };
  auto plain_checker = make(arm_);
  auto padded_checker = make(padded_arm);
  ASSERT_TRUE(plain_checker.ok() && padded_checker.ok());
  const Eigen::VectorXd state = Concat(Degrees({-90, 0, 0, 0, 0, 0}), Degrees({90, 0, 0, 0, 0, 0}));
  absl::StatusOr<double> gap = (*plain_checker)->MinimumDistance(state);
  ASSERT_TRUE(gap.ok());
  ASSERT_GT(*gap, 0.0);
  ASSERT_LT(*gap, 0.1) << "gap " << *gap;
  EXPECT_TRUE((*plain_checker)->IsCollisionFree(state));
  EXPECT_FALSE((*padded_checker)->IsCollisionFree(state));
}

// Padding is a margin against the other arm and the environment; an arm's own links keep their real shapes
// (a padded folded arm would collide with itself).
TEST_F(CellCollisionCheckerTest, PaddingLeavesSelfPairsUnpadded) {
  ArmCollisionOptions padded_options;
  padded_options.padding_m = 0.03;
  auto padded = ArmCollisionModel::Create(robot_, padded_options);
  ASSERT_TRUE(padded.ok());
  std::shared_ptr<const ArmCollisionModel> padded_arm = std::move(padded).value();
  CollisionCheckerOptions self_only;
  self_only.check_arm_arm = false;
  self_only.check_environment = false;
  auto make = [&](std::shared_ptr<const ArmCollisionModel> model) {
    std::vector<ArmPlacement> arms;
    arms.push_back({"left", model, Eigen::Isometry3d::Identity(), std::nullopt});
    return CellCollisionChecker::Create(std::move(arms), {}, self_only);
  };
  auto plain_checker = make(arm_);
  auto padded_checker = make(padded_arm);
  ASSERT_TRUE(plain_checker.ok() && padded_checker.ok());
  // A seeded folded pose whose links pass within the padding of each other without touching.
  std::mt19937 generator(3);
  int near_misses = 0;
  for (int trial = 0; trial < 5000 && near_misses < 5; ++trial) {
    const Eigen::VectorXd q = RandomJoints(&generator);
    absl::StatusOr<double> gap = (*plain_checker)->MinimumDistance(q);
    ASSERT_TRUE(gap.ok());
    if (!(*gap > 0.002 && *gap < padded_options.padding_m)) continue;
    ++near_misses;
    EXPECT_TRUE((*plain_checker)->IsCollisionFree(q));
    EXPECT_TRUE((*padded_checker)->IsCollisionFree(q)) << "gap " << *gap;
    absl::StatusOr<double> padded_gap = (*padded_checker)->MinimumDistance(q);
    ASSERT_TRUE(padded_gap.ok());
    EXPECT_NEAR(*padded_gap, *gap, 1e-9);
  }
  EXPECT_EQ(near_misses, 5);
  // The same padded model still pads against the environment: a box just below the tool tip.
  const Eigen::VectorXd q = home_;
  BoxObstacle below;
  below.name = "below";
  below.size_m = Eigen::Vector3d(0.1, 0.1, 0.02);
  below.pose_in_world.translation() = robot_->ToolPose(q).translation() - Eigen::Vector3d(0, 0, 0.02);
  std::vector<ArmPlacement> arms;
  arms.push_back({"left", padded_arm, Eigen::Isometry3d::Identity(), std::nullopt});
  auto padded_world = CellCollisionChecker::Create(arms, {below});
  arms[0].model = arm_;
  auto plain_world = CellCollisionChecker::Create(arms, {below});
  ASSERT_TRUE(padded_world.ok() && plain_world.ok());
  EXPECT_TRUE((*plain_world)->IsCollisionFree(q));
  EXPECT_FALSE((*padded_world)->IsCollisionFree(q));
}

TEST_F(CellCollisionCheckerTest, ToolEnvelopeRejectsATipOutsideAndNamesIt) {
  const Eigen::VectorXd state = Concat(home_, home_);
  const Eigen::Vector3d left_tip = robot_->ToolPose(home_).translation() + Eigen::Vector3d(0, 0.25, 0);
  const Eigen::Vector3d right_tip = robot_->ToolPose(home_).translation() + Eigen::Vector3d(0, -0.25, 0);
  CollisionCheckerOptions roomy;
  roomy.tool_envelope = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -0.01), Eigen::Vector3d(1, 1, 1));
  // Cuts just above the left tool tip's y: only the left arm is outside.
  CollisionCheckerOptions tight = roomy;
  tight.tool_envelope->max().y() = left_tip.y() - 0.01;
  auto free_checker = MakeDualArm(0.25, {Table()}, std::nullopt, roomy);
  auto outside_checker = MakeDualArm(0.25, {Table()}, std::nullopt, tight);
  ASSERT_NE(free_checker, nullptr);
  ASSERT_NE(outside_checker, nullptr);
  ASSERT_GT(right_tip.y(), tight.tool_envelope->min().y());
  EXPECT_TRUE(free_checker->IsCollisionFree(state));
  EXPECT_FALSE(outside_checker->IsCollisionFree(state));
  absl::StatusOr<CollisionReport> report = outside_checker->Check(state);
  ASSERT_TRUE(report.ok());
  ASSERT_EQ(report->contacts.size(), 1u);
  EXPECT_EQ(report->contacts[0].body_a, "left/tool_tip");
  EXPECT_EQ(report->contacts[0].body_b, kSafetyEnvelopeBody);
  absl::StatusOr<double> distance = outside_checker->MinimumDistance(state);
  ASSERT_TRUE(distance.ok());
  EXPECT_EQ(*distance, 0.0);
  // A segment that swings the left tool out through +y is rejected, the same one with a roomy envelope not.
  const Eigen::VectorXd swung = Concat(Degrees({60, -90, 90, -90, -90, 0}), home_);
  CollisionCheckerOptions at_home = roomy;
  at_home.tool_envelope->max().y() = left_tip.y() + 0.01;
  auto home_checker = MakeDualArm(0.25, {Table()}, std::nullopt, at_home);
  ASSERT_NE(home_checker, nullptr);
  EXPECT_TRUE(home_checker->IsCollisionFree(state));
  EXPECT_FALSE(home_checker->IsSegmentCollisionFree(state.data(), swung.data(), 0.01));
  EXPECT_TRUE(free_checker->IsSegmentCollisionFree(state.data(), swung.data(), 0.01));
}

TEST_F(CellCollisionCheckerTest, PathChecksFindTheFirstCollidingSegment) {
  auto checker = MakeDualArm(0.25, {Table()});
  ASSERT_NE(checker, nullptr);
  const Eigen::VectorXd start = Concat(home_, home_);
  Eigen::VectorXd raised = start;
  raised[1] -= 20 * kDeg;  // Left upper arm further back: still free.
  Eigen::VectorXd into_table = start;
  into_table.head(6) = Degrees({0, 60, 0, 0, 0, 0});
  ASSERT_TRUE(checker->IsCollisionFree(raised));
  ASSERT_FALSE(checker->IsCollisionFree(into_table));
  EXPECT_TRUE(checker->IsSegmentCollisionFree(start.data(), raised.data(), 0.02));
  EXPECT_FALSE(checker->IsSegmentCollisionFree(start.data(), into_table.data(), 0.02));

  absl::StatusOr<CellCollisionChecker::PathCheck> path = checker->CheckPath({start, raised, start, into_table}, 0.02);
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_FALSE(path->collision_free);
  EXPECT_EQ(path->segment, 2);
  EXPECT_GT(path->fraction, 0.0);
  EXPECT_LE(path->fraction, 1.0);
  EXPECT_TRUE(path->report.in_collision());

  absl::StatusOr<CellCollisionChecker::PathCheck> free_path = checker->CheckPath({start, raised, start}, 0.02);
  ASSERT_TRUE(free_path.ok());
  EXPECT_TRUE(free_path->collision_free);

  absl::StatusOr<CellCollisionChecker::PathCheck> bad = checker->CheckPath({start, Eigen::VectorXd::Zero(3)}, 0.02);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("waypoints[1]"));
  EXPECT_EQ(checker->CheckPath({start}, 0.0).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(CellCollisionCheckerTest, ConcurrentQueriesMatchSerialOnes) {
  auto checker = MakeDualArm(0.25, {Table()});
  ASSERT_NE(checker, nullptr);
  std::mt19937 generator(23);
  std::vector<Eigen::VectorXd> states;
  for (int i = 0; i < 400; ++i) states.push_back(Concat(RandomJoints(&generator), RandomJoints(&generator)));
  std::vector<char> serial(states.size());
  for (size_t i = 0; i < states.size(); ++i) serial[i] = checker->IsCollisionFree(states[i]);
  std::vector<char> first(states.size());
  std::vector<char> second(states.size());
  std::thread a([&] {
    for (size_t i = 0; i < states.size(); ++i) first[i] = checker->IsCollisionFree(states[i]);
  });
  std::thread b([&] {
    for (size_t i = states.size(); i-- > 0;) second[i] = checker->IsCollisionFree(states[i]);
  });
  a.join();
  b.join();
  EXPECT_EQ(first, serial);
  EXPECT_EQ(second, serial);
}

// A box a frozen arm rests against (BoxObstacle::touching_arms) is no collision for that arm, and still one
// for every other arm.
TEST_F(CellCollisionCheckerTest, ABoxTouchingAnArmIsIgnoredForThatArmOnly) {
  BoxObstacle table = Table();
  table.touching_arms = {"left"};
  auto checker = MakeDualArm(0.25, {table});
  ASSERT_NE(checker, nullptr);
  auto table_contacts = [&](const Eigen::VectorXd& state, const std::string& arm) {
    absl::StatusOr<CollisionReport> report = checker->Check(state);
    EXPECT_TRUE(report.ok()) << report.status();
    int count = 0;
    for (const CollisionContact& contact : report->contacts) {
      if (contact.body_b == "table" && absl::StartsWith(contact.body_a, arm + "/")) ++count;
    }
    return count;
  };
  // J2 = +60 deg: the elbow below the table top (ArmThroughTheTableCollides).
  const Eigen::VectorXd down = Degrees({0, 60, 0, 0, 0, 0});
  EXPECT_EQ(table_contacts(Concat(down, home_), "left"), 0);
  EXPECT_GT(table_contacts(Concat(home_, down), "right"), 0);
  EXPECT_FALSE(checker->IsCollisionFree(Concat(home_, down)));
  absl::StatusOr<double> distance = checker->MinimumDistance(Concat(home_, down));
  ASSERT_TRUE(distance.ok());
  EXPECT_LE(*distance, 0.0);

  BoxObstacle unknown = Table();
  unknown.touching_arms = {"middle"};
  absl::Status bad =
      CellCollisionChecker::Create({{"left", arm_, Eigen::Isometry3d::Identity(), std::nullopt}}, {unknown})
          .status();
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.message(), HasSubstr("touching_arms: unknown arm 'middle'"));
}

// One tray held by both arms (same held name): its two copies are one body, and each may touch the other
// holder's tool that grips it; against the other arm's other links and the environment it still counts. Two
// different objects in the same place collide.
TEST_F(CellCollisionCheckerTest, AnObjectHeldByBothArmsIsOneBody) {
  const Eigen::Isometry3d left_base = MakePoseXyzYaw(Eigen::Vector3d(0, 0.15, 0), 0.0);
  const Eigen::Isometry3d right_base = MakePoseXyzYaw(Eigen::Vector3d(0, -0.15, 0), 0.0);
  const Eigen::Isometry3d left_tool = left_base * robot_->ToolPose(home_);
  const Eigen::Isometry3d right_tool = right_base * robot_->ToolPose(home_);
  const Eigen::Vector3d span = right_tool.translation() - left_tool.translation();
  ASSERT_GT(span.norm(), 0.2);
  // The tray: its top at the tool tips, a handle under each, 2 cm past each tool.
  BoxObstacle tray;
  tray.name = "tray";
  tray.pose_in_world = MakePoseXyzYaw(
      0.5 * (left_tool.translation() + right_tool.translation()) - Eigen::Vector3d(0, 0, 0.025),
      std::atan2(span.y(), span.x()));
  tray.size_m = Eigen::Vector3d(span.norm() + 0.04, 0.06, 0.05);
  auto make = [&](const std::string& left_name, const std::string& right_name,
                  std::vector<BoxObstacle> boxes) {
    BoxObstacle left_copy = tray, right_copy = tray;
    left_copy.name = left_name;
    right_copy.name = right_name;
    std::vector<ArmPlacement> arms;
    arms.push_back({"left", arm_, left_base, GraspedAsSeen(left_tool, left_copy)});
    arms.push_back({"right", arm_, right_base, GraspedAsSeen(right_tool, right_copy)});
    auto checker = CellCollisionChecker::Create(std::move(arms), std::move(boxes));
    EXPECT_TRUE(checker.ok()) << checker.status();
    return checker.ok() ? std::move(checker).value() : nullptr;
  };
  const Eigen::VectorXd q = Concat(home_, home_);
  auto jointly = make("tray", "tray", {});
  ASSERT_NE(jointly, nullptr);
  absl::StatusOr<CollisionReport> free = jointly->Check(q);
  ASSERT_TRUE(free.ok());
  EXPECT_FALSE(free->in_collision()) << free->contacts[0].body_a << " / " << free->contacts[0].body_b;

  auto two_objects = make("tray_a", "tray_b", {});
  ASSERT_NE(two_objects, nullptr);
  EXPECT_FALSE(two_objects->IsCollisionFree(q));  // Two bodies in one place.

  BoxObstacle post;
  post.name = "post";
  post.pose_in_world = tray.pose_in_world;
  post.size_m = Eigen::Vector3d(0.02, 0.02, 0.2);
  auto through_post = make("tray", "tray", {post});
  ASSERT_NE(through_post, nullptr);
  absl::StatusOr<CollisionReport> hit = through_post->Check(q);
  ASSERT_TRUE(hit.ok());
  ASSERT_TRUE(hit->in_collision());
  EXPECT_EQ(hit->contacts[0].body_b, "post");
  EXPECT_NE(hit->contacts[0].body_a.find("/held:tray"), std::string::npos) << hit->contacts[0].body_a;
}

TEST_F(CellCollisionCheckerTest, RejectsBadInput) {
  auto checker = MakeDualArm(0.25, {Table()});
  ASSERT_NE(checker, nullptr);
  EXPECT_EQ(checker->Check(Eigen::VectorXd::Zero(6)).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(checker->IsCollisionFree(Eigen::VectorXd::Zero(7)));
  Eigen::VectorXd nan = Concat(home_, home_);
  nan[8] = std::nan("");
  EXPECT_EQ(checker->MinimumDistance(nan).status().code(), absl::StatusCode::kInvalidArgument);

  auto create = [&](std::vector<ArmPlacement> arms, std::vector<BoxObstacle> boxes) {
    return CellCollisionChecker::Create(std::move(arms), std::move(boxes)).status();
  };
  EXPECT_EQ(create({}, {}).code(), absl::StatusCode::kInvalidArgument);
  absl::Status duplicate = create({{"left", arm_, Eigen::Isometry3d::Identity(), std::nullopt},
                                   {"left", arm_, Eigen::Isometry3d::Identity(), std::nullopt}},
                                  {});
  EXPECT_EQ(duplicate.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(duplicate.message(), HasSubstr("duplicate"));
  EXPECT_EQ(create({{"left", nullptr, Eigen::Isometry3d::Identity(), std::nullopt}}, {}).code(),
            absl::StatusCode::kInvalidArgument);
  BoxObstacle flat = Table();
  flat.size_m.z() = 0.0;
  absl::Status bad_box = create({{"left", arm_, Eigen::Isometry3d::Identity(), std::nullopt}}, {flat});
  EXPECT_EQ(bad_box.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad_box.message(), HasSubstr("table"));
  HeldObject empty;
  EXPECT_EQ(create({{"left", arm_, Eigen::Isometry3d::Identity(), empty}}, {}).code(),
            absl::StatusCode::kInvalidArgument);
  ArmCollisionOptions bad_pair;
  bad_pair.disabled_link_pairs = {{"link1", "no_such_link"}};
  EXPECT_EQ(ArmCollisionModel::Create(robot_, bad_pair).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::robot
