#include "services/arm_gateway/backends/sim/mjcf_builder.h"

#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/sim/mujoco_model.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"
#include "services/arm_gateway/backends/sim/urdf_chain.h"

namespace exs2d::arm_gateway::sim {
namespace {

using ::testing::HasSubstr;

class MjcfBuilderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto config = testing::DefaultCellConfig();
    ASSERT_TRUE(config.ok()) << config.status();
    config_ = *config;
    for (const SimArmSpec& arm : config_.arms) {
      auto chain = ParseUrdfChain(arm.urdf_xml, arm.base_link, arm.tool_frame);
      ASSERT_TRUE(chain.ok()) << chain.status();
      chains_.push_back(*chain);
    }
  }
  SimWorldConfig config_;
  std::vector<UrdfChain> chains_;
};

TEST_F(MjcfBuilderTest, ParsesThePro630ChainWithCapsules) {
  const UrdfChain& chain = chains_[0];
  EXPECT_EQ(chain.dof(), 6);
  EXPECT_EQ(chain.links.front().name, "base_link");
  EXPECT_EQ(chain.links.back().name, "tool_tip");
  EXPECT_THAT(chain.JointNames(), ::testing::ElementsAre("joint1", "joint2", "joint3", "joint4", "joint5", "joint6"));
  int capsules = 0;
  for (const UrdfChainLink& link : chain.links) {
    for (const UrdfCollision& c : link.collisions) capsules += c.shape == UrdfCollision::Shape::kCapsule;
  }
  EXPECT_GE(capsules, 7);
  EXPECT_NEAR(chain.links[2].lower_rad, -4.71238898, 1e-8);  // joint2 -270 deg
}

TEST_F(MjcfBuilderTest, CompilesWithObjectsAndPredefinesOneWeldPerArmAndMovableObject) {
  std::vector<SimObjectSpec> objects = {testing::MakeBlock("a", 0.3, 0.0, 0.0), testing::MakeBlock("b", 0.3, 0.1, 0.0)};
  SimObjectSpec bowl = testing::MakeBlock("bowl", 0.4, 0.0, 0.0, 0.1);
  bowl.movable = false;
  objects.push_back(bowl);
  auto xml = BuildMjcf(config_, chains_, objects);
  ASSERT_TRUE(xml.ok()) << xml.status();
  auto model = LoadMjcfFromString(*xml);
  ASSERT_TRUE(model.ok()) << model.status() << "\n" << *xml;
  EXPECT_EQ((*model)->neq, 2 * 2);
  EXPECT_EQ((*model)->nu, 2 * 6 * 2);
  EXPECT_EQ((*model)->nq, 2 * 6 + 2 * 7);  // two arms + two free blocks; the bowl is static
  for (int e = 0; e < (*model)->neq; ++e) EXPECT_EQ((*model)->eq_active[e], 0);
  const int arm_geom = mj_name2id(model->get(), mjOBJ_GEOM, "a0_l2_g0");
  ASSERT_GE(arm_geom, 0);
  EXPECT_EQ((*model)->geom_type[arm_geom], mjGEOM_CAPSULE);
}

// Issue 15 point 3: an arm with a parallel gripper gets two finger slide joints with force-limited position
// actuators and no suction welds; the other arm keeps its cup and welds.
TEST_F(MjcfBuilderTest, AParallelGripperArmHasTwoFingerSlidesWithActuatorsAndNoWelds) {
  config_.arms[0].has_parallel_gripper = true;
  config_.arms[0].gripper.stroke_m = 0.07;
  const std::vector<SimObjectSpec> objects = {testing::MakeBlock("a", 0.3, 0.0, 0.0),
                                              testing::MakeBlock("b", 0.3, 0.1, 0.0)};
  auto xml = BuildMjcf(config_, chains_, objects);
  ASSERT_TRUE(xml.ok()) << xml.status();
  auto model = LoadMjcfFromString(*xml);
  ASSERT_TRUE(model.ok()) << model.status() << "\n" << *xml;
  const mjModel* m = model->get();
  EXPECT_EQ(m->neq, 2 + 1);             // arm 1 (suction) x two blocks, and arm 0's finger coupling
  EXPECT_EQ(m->nu, 2 * 6 * 2 + 2);      // + two finger actuators
  EXPECT_EQ(m->nq, 2 * 6 + 2 + 2 * 7);  // + two finger slides
  EXPECT_LT(mj_name2id(m, mjOBJ_GEOM, MjcfNames::CupGeom(0).c_str()), 0);
  EXPECT_GE(mj_name2id(m, mjOBJ_GEOM, MjcfNames::CupGeom(1).c_str()), 0);
  for (int f = 0; f < 2; ++f) {
    const int joint = mj_name2id(m, mjOBJ_JOINT, MjcfNames::FingerJoint(0, f).c_str());
    ASSERT_GE(joint, 0);
    EXPECT_EQ(m->jnt_type[joint], mjJNT_SLIDE);
    EXPECT_NEAR(m->jnt_range[2 * joint + 1], 0.035, 1e-12);
    const int actuator = mj_name2id(m, mjOBJ_ACTUATOR, MjcfNames::FingerActuator(0, f).c_str());
    ASSERT_GE(actuator, 0);
    EXPECT_NEAR(m->actuator_forcerange[2 * actuator + 1], config_.physics.gripper_force_n, 1e-12);
    const int geom = mj_name2id(m, mjOBJ_GEOM, MjcfNames::FingerGeom(0, f).c_str());
    ASSERT_GE(geom, 0);
    EXPECT_EQ(m->geom_condim[geom], 4);
    EXPECT_NEAR(m->geom_friction[3 * geom], config_.physics.gripper_friction, 1e-12);
    // The finger hangs from the tool body: it moves with the arm.
    EXPECT_EQ(m->body_parentid[m->geom_bodyid[geom]],
              mj_name2id(m, mjOBJ_BODY, MjcfNames::ToolBody(0).c_str()));
  }

  config_.arms[0].gripper.finger_length_m = 0.0;
  EXPECT_THAT(std::string(ValidateWorldConfig(config_, chains_).message()),
              HasSubstr("arms[0].gripper.finger_length_m"));
  config_.arms[0].gripper.finger_length_m = 0.04;
  config_.physics.gripper_force_n = -1.0;
  EXPECT_THAT(std::string(ValidateWorldConfig(config_, chains_).message()),
              HasSubstr("physics.gripper_force_n"));
}

TEST_F(MjcfBuilderTest, RejectsBadObjectsNamingTheField) {
  SimObjectSpec block = testing::MakeBlock("a", 0.3, 0.0, 0.0);
  block.mass_kg = 0.0;
  absl::Status status = ValidateObjects({block});
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("objects[0].mass_kg"));

  SimObjectSpec flat = testing::MakeBlock("b", 0.3, 0.0, 0.0);
  flat.boxes[0].size_m.z() = 0.0;
  status = ValidateObjects({testing::MakeBlock("a", 0.3, 0.0, 0.0), flat});
  EXPECT_THAT(std::string(status.message()), HasSubstr("objects[1].boxes[0].size_m"));

  status = ValidateObjects({testing::MakeBlock("a", 0.3, 0.0, 0.0), testing::MakeBlock("a", 0.3, 0.1, 0.0)});
  EXPECT_THAT(std::string(status.message()), HasSubstr("duplicate id"));
}

TEST_F(MjcfBuilderTest, RejectsBadConfigNamingTheField) {
  SimWorldConfig config = config_;
  config.arms[1].park_joints_rad = {0.0};
  EXPECT_THAT(std::string(ValidateWorldConfig(config, chains_).message()),
              HasSubstr("arms[1].park_joints_rad"));
  config = config_;
  config.arms[0].park_joints_rad[2] = 3.0;  // joint3 is limited to +-150 deg
  EXPECT_THAT(std::string(ValidateWorldConfig(config, chains_).message()),
              HasSubstr("arms[0].park_joints_rad[2]"));
  config = config_;
  config.camera.intrinsics.fy_px = 400.0;
  EXPECT_THAT(std::string(ValidateWorldConfig(config, chains_).message()),
              HasSubstr("camera.intrinsics.fx_px"));
  config = config_;
  config.physics.control_period_s = 0.003;
  EXPECT_THAT(std::string(ValidateWorldConfig(config, chains_).message()), HasSubstr("physics.control_period_s"));
  config = config_;
  config.arms[1].name = "left";
  EXPECT_THAT(std::string(ValidateWorldConfig(config, chains_).message()), HasSubstr("duplicate arm name"));
}

TEST(UrdfChainTest, RejectsMissingLinksAndGarbage) {
  EXPECT_EQ(ParseUrdfChain("<robot", "base_link", "tool").status().code(), absl::StatusCode::kInvalidArgument);
  const std::string urdf = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>)";
  EXPECT_THAT(std::string(ParseUrdfChain(urdf, "a", "c").status().message()), HasSubstr("tool_frame"));
  EXPECT_THAT(std::string(ParseUrdfChain(urdf, "b", "a").status().message()), HasSubstr("not an ancestor"));
  EXPECT_THAT(std::string(ParseUrdfChain(urdf, "a", "b").status().message()), HasSubstr("not revolute"));
}

TEST(MujocoModelTest, ReportsCompilerErrors) {
  auto model = LoadMjcfFromString("<mujoco><worldbody><geom type=\"box\"/></worldbody></mujoco>");
  EXPECT_EQ(model.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(LoadMjcfFromString("").status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::arm_gateway::sim
