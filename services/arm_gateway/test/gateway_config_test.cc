// The gateway's config: the backend name (one of ArmBackends(), an unknown one refused listing them),
// fault-injection keys (sim.fault_injection.*), per-arm Pro 630 controller addresses
// (elephant.arms.<arm>.address), both from the file and from EXS2D_ARM_GATEWAY_* environment variables,
// validated against the cell with the key named.
#include "services/arm_gateway/gateway_config.h"

#include <map>
#include <string>

#include "common/cell/cell_config.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::arm_gateway {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

EnvLookup FakeEnv(std::map<std::string, std::string> vars) {
  return [vars](const std::string& name) -> absl::optional<std::string> {
    auto it = vars.find(name);
    if (it == vars.end()) return absl::nullopt;
    return it->second;
  };
}

cell::CellConfig LabCell() {
  absl::StatusOr<cell::CellConfig> cell = cell::LoadCellConfigFile("deploy/cells/pro630_lab.yaml");
  EXPECT_TRUE(cell.ok()) << cell.status();
  return cell.ok() ? *cell : cell::CellConfig{};
}

// Reads `yaml` with `env`, applies it to the lab cell; returns the status of the first failing step.
absl::Status Load(const std::string& yaml, std::map<std::string, std::string> env, GatewayConfig* config,
                  cell::CellConfig* cell) {
  absl::StatusOr<ConfigReader> reader = ConfigReader::FromYamlString(yaml, "arm_gateway", FakeEnv(std::move(env)));
  if (!reader.ok()) return reader.status();
  absl::StatusOr<GatewayConfig> read = ReadGatewayConfig(*reader);
  if (!read.ok()) return read.status();
  *config = *read;
  *cell = LabCell();
  if (absl::Status applied = ApplyCellSettings(*reader, *config, cell); !applied.ok()) return applied;
  return reader->CheckAllKeysUsed();
}

TEST(GatewayConfigTest, BackendNamesTheRegisteredArmBackends) {
  EXPECT_THAT(ArmBackends().names(), ElementsAre("sim", "elephant", "fake"));
  GatewayConfig config;
  cell::CellConfig cell;
  ASSERT_TRUE(Load("", {}, &config, &cell).ok());
  EXPECT_EQ(config.backend.backend, "sim") << "the default";
  ASSERT_TRUE(Load("", {{"EXS2D_ARM_GATEWAY_BACKEND", "fake"}}, &config, &cell).ok());
  EXPECT_EQ(config.backend.backend, "fake");
}

TEST(GatewayConfigTest, UnknownBackendIsRefusedNamingTheKeyAndTheKnownBackends) {
  GatewayConfig config;
  cell::CellConfig cell;
  absl::Status status = Load("backend: mujoco\n", {}, &config, &cell);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(),
            "config key 'backend': unknown arm backend 'mujoco' (known: sim, elephant, fake)");
}

TEST(GatewayConfigTest, FaultInjectionIsOffByDefaultAndSetFromTheEnvironment) {
  GatewayConfig config;
  cell::CellConfig cell;
  ASSERT_TRUE(Load("backend: sim\n", {}, &config, &cell).ok());
  EXPECT_EQ(config.backend.sim.fault_injection_arm, "");
  EXPECT_EQ(config.backend.sim.fault_injection_after_rounds, 0);

  ASSERT_TRUE(Load("backend: sim\n",
                   {{"EXS2D_ARM_GATEWAY_SIM_FAULT_INJECTION_ARM", "right"},
                    {"EXS2D_ARM_GATEWAY_SIM_FAULT_INJECTION_AFTER_ROUNDS", "1"}},
                   &config, &cell)
                  .ok());
  EXPECT_EQ(config.backend.sim.fault_injection_arm, "right");
  EXPECT_EQ(config.backend.sim.fault_injection_after_rounds, 1);
}

TEST(GatewayConfigTest, LivenessTimeoutDefaultsShortAndIsValidatedNamingTheKey) {
  GatewayConfig config;
  cell::CellConfig cell;
  ASSERT_TRUE(Load("backend: elephant\n", {}, &config, &cell).ok());
  EXPECT_DOUBLE_EQ(config.backend.elephant.liveness_timeout_s, 0.3);
  EXPECT_DOUBLE_EQ(config.backend.elephant.command_timeout_s, 10.0);
  ASSERT_TRUE(Load("", {{"EXS2D_ARM_GATEWAY_ELEPHANT_LIVENESS_TIMEOUT_S", "0.5"}}, &config, &cell).ok());
  EXPECT_DOUBLE_EQ(config.backend.elephant.liveness_timeout_s, 0.5);
  absl::Status zero = Load("elephant:\n  liveness_timeout_s: 0\n", {}, &config, &cell);
  EXPECT_EQ(zero.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(zero.message()), HasSubstr("elephant.liveness_timeout_s"));
}

// Issue 17 point 4: the per-client world quota and the idle reaper's timeout, bounded and named.
TEST(GatewayConfigTest, WorldQuotaAndIdleTimeoutHaveDefaultsAndBoundsNamingTheKey) {
  GatewayConfig config;
  cell::CellConfig cell;
  ASSERT_TRUE(Load("backend: sim\n", {}, &config, &cell).ok());
  EXPECT_EQ(config.gateway.max_worlds, 64);
  EXPECT_EQ(config.gateway.max_worlds_per_client, 32);
  EXPECT_DOUBLE_EQ(config.gateway.world_idle_timeout_s, 600.0);
  ASSERT_TRUE(Load("sim:\n  world_idle_timeout_s: 0\n",
                   {{"EXS2D_ARM_GATEWAY_SIM_MAX_WORLDS_PER_CLIENT", "4"}}, &config, &cell)
                  .ok());
  EXPECT_EQ(config.gateway.max_worlds_per_client, 4);
  EXPECT_DOUBLE_EQ(config.gateway.world_idle_timeout_s, 0.0);
  for (const char* yaml : {"sim:\n  world_idle_timeout_s: 0.5\n", "sim:\n  world_idle_timeout_s: -1\n",
                           "sim:\n  world_idle_timeout_s: 90000\n"}) {
    absl::Status bad = Load(yaml, {}, &config, &cell);
    EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument) << yaml;
    EXPECT_THAT(std::string(bad.message()), HasSubstr("sim.world_idle_timeout_s")) << yaml;
  }
  for (const char* yaml :
       {"sim:\n  max_worlds_per_client: 0\n", "sim:\n  max_worlds: 8\n  max_worlds_per_client: 9\n"}) {
    absl::Status bad = Load(yaml, {}, &config, &cell);
    EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument) << yaml;
    EXPECT_THAT(std::string(bad.message()), HasSubstr("sim.max_worlds_per_client")) << yaml;
  }
}

TEST(GatewayConfigTest, FaultInjectionRejectsAnUnknownArmOrANegativeCountNamingTheKey) {
  GatewayConfig config;
  cell::CellConfig cell;
  absl::Status unknown = Load("sim:\n  fault_injection:\n    arm: middle\n", {}, &config, &cell);
  EXPECT_EQ(unknown.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(unknown.message()), HasSubstr("sim.fault_injection.arm"));
  EXPECT_THAT(std::string(unknown.message()), HasSubstr("middle"));
  absl::Status negative = Load("", {{"EXS2D_ARM_GATEWAY_SIM_FAULT_INJECTION_AFTER_ROUNDS", "-1"}}, &config, &cell);
  EXPECT_EQ(negative.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(negative.message()), HasSubstr("sim.fault_injection.after_rounds"));
}

TEST(GatewayConfigTest, ArmAddressesOverrideTheCellFileFromFileOrEnvironment) {
  GatewayConfig config;
  cell::CellConfig cell;
  const std::string yaml = "backend: elephant\nelephant:\n  arms:\n    right:\n      address: lab-right.local\n";
  ASSERT_TRUE(Load(yaml, {{"EXS2D_ARM_GATEWAY_ELEPHANT_ARMS_LEFT_ADDRESS", "192.168.1.21:5003"}}, &config, &cell).ok());
  const cell::ArmConfig* left = cell.FindArm("left");
  const cell::ArmConfig* right = cell.FindArm("right");
  ASSERT_NE(left, nullptr);
  ASSERT_NE(right, nullptr);
  EXPECT_EQ(left->hardware.host, "192.168.1.21");
  EXPECT_EQ(left->hardware.port, 5003);
  EXPECT_EQ(right->hardware.host, "lab-right.local");
  EXPECT_EQ(right->hardware.port, 5002) << "no port given: the cell file's stays";

  ASSERT_TRUE(Load("", {{"EXS2D_ARM_GATEWAY_ELEPHANT_ARMS_LEFT_ADDRESS", "[fe80::1]:5001"}}, &config, &cell).ok());
  EXPECT_EQ(cell.FindArm("left")->hardware.host, "fe80::1");
  EXPECT_EQ(cell.FindArm("left")->hardware.port, 5001);
  // Nothing set: the cell file's addresses.
  ASSERT_TRUE(Load("", {}, &config, &cell).ok());
  EXPECT_EQ(cell.FindArm("left")->hardware.host, LabCell().FindArm("left")->hardware.host);
}

TEST(GatewayConfigTest, BadArmAddressesAreRejectedNamingTheKey) {
  for (const std::string bad : {"host:0", "host:70000", "host:abc", ":5001", "host:", "a:b:c", "[::1", "two words"}) {
    GatewayConfig config;
    cell::CellConfig cell;
    absl::Status status = Load("", {{"EXS2D_ARM_GATEWAY_ELEPHANT_ARMS_LEFT_ADDRESS", bad}}, &config, &cell);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_THAT(std::string(status.message()), HasSubstr("elephant.arms.left.address")) << bad;
  }
  // An address for an arm the cell does not have is an unknown key.
  GatewayConfig config;
  cell::CellConfig cell;
  absl::Status unknown = Load("elephant:\n  arms:\n    middle:\n      address: 10.0.0.1\n", {}, &config, &cell);
  EXPECT_EQ(unknown.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(unknown.message()), HasSubstr("elephant.arms.middle.address"));
}

}  // namespace
}  // namespace exs2d::arm_gateway
