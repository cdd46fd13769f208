// The coordinator's config (coordinator_config.h): a key left out keeps RoundPlannerOptions' default, the
// shipped config.yaml reads back to those defaults, the joint-carry and fold settings are keys of their own,
// and a value out of its range is refused naming the key.
#include "services/coordinator/coordinator_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "tests/support/service_process.h"

namespace exs2d::coordinator {
namespace {

using ::testing::HasSubstr;

absl::StatusOr<CoordinatorConfig> Read(absl::string_view yaml) {
  absl::StatusOr<ConfigReader> reader =
      ConfigReader::FromYamlString(yaml, "coordinator", [](const std::string&) { return absl::nullopt; });
  if (!reader.ok()) return reader.status();
  return ReadCoordinatorConfig(*reader);
}

// The planner options a config sets, against RoundPlannerOptions' defaults.
void ExpectThePlannersDefaults(const RoundPlannerOptions& p) {
  const RoundPlannerOptions defaults;
  EXPECT_EQ(p.approach_height_m, defaults.approach_height_m);
  EXPECT_EQ(p.stagger_distance_m, defaults.stagger_distance_m);
  EXPECT_EQ(p.fold_lift_m, defaults.fold_lift_m);
  EXPECT_EQ(p.fold_arc_height_m, defaults.fold_arc_height_m);
  EXPECT_EQ(p.joint_carry_max_speed_mps, defaults.joint_carry_max_speed_mps);
  EXPECT_EQ(p.joint_carry_max_accel_mps2, defaults.joint_carry_max_accel_mps2);
}

TEST(CoordinatorConfigTest, KeysLeftOutKeepThePlannersDefaults) {
  absl::StatusOr<CoordinatorConfig> config = Read("server: {port: 50051}\n");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->cell_path, "deploy/cells/sim_default.yaml");
  ExpectThePlannersDefaults(config->options.planner);
}

TEST(CoordinatorConfigTest, TheShippedConfigIsThePlannersDefaults) {
  absl::StatusOr<ConfigReader> reader =
      ConfigReader::FromFile(testing::SourcePath("services/coordinator/config.yaml"), "coordinator",
                             [](const std::string&) { return absl::nullopt; });
  ASSERT_TRUE(reader.ok()) << reader.status();
  absl::StatusOr<CoordinatorConfig> config = ReadCoordinatorConfig(*reader);
  ASSERT_TRUE(config.ok()) << config.status();
  ExpectThePlannersDefaults(config->options.planner);
}

TEST(CoordinatorConfigTest, TheFoldAndJointCarrySettingsAreRead) {
  absl::StatusOr<CoordinatorConfig> config = Read(
      "motion: {fold_lift_m: 0.02, fold_arc_height_m: 0.12, joint_carry_max_speed_mps: 0.05, "
      "joint_carry_max_accel_mps2: 0.3}\n");
  ASSERT_TRUE(config.ok()) << config.status();
  const RoundPlannerOptions& p = config->options.planner;
  EXPECT_DOUBLE_EQ(p.fold_lift_m, 0.02);
  EXPECT_DOUBLE_EQ(p.fold_arc_height_m, 0.12);
  EXPECT_DOUBLE_EQ(p.joint_carry_max_speed_mps, 0.05);
  EXPECT_DOUBLE_EQ(p.joint_carry_max_accel_mps2, 0.3);
}

TEST(CoordinatorConfigTest, AValueOutOfItsRangeIsRefusedNamingTheKey) {
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"motion: {fold_lift_m: 0}\n", "motion.fold_lift_m"},
           {"motion: {fold_lift_m: 0.5}\n", "motion.fold_lift_m"},
           {"motion: {fold_arc_height_m: -0.01}\n", "motion.fold_arc_height_m"},
           {"motion: {joint_carry_max_speed_mps: 2}\n", "motion.joint_carry_max_speed_mps"},
           {"motion: {joint_carry_max_accel_mps2: nan}\n", "motion.joint_carry_max_accel_mps2"},
           {"motion: {approach_height_m: 0}\n", "motion.approach_height_m"}}) {
    absl::StatusOr<CoordinatorConfig> config = Read(yaml);
    ASSERT_FALSE(config.ok()) << yaml;
    EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument) << yaml;
    EXPECT_THAT(std::string(config.status().message()), HasSubstr(key)) << yaml;
  }
}

}  // namespace
}  // namespace exs2d::coordinator
