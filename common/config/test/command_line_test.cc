#include "common/config/command_line.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"

namespace exs2d {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

EnvLookup FakeEnv(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const std::string& name) -> absl::optional<std::string> {
    auto it = vars.find(name);
    if (it == vars.end()) return absl::nullopt;
    return it->second;
  };
}

TEST(CommandLineTest, ParsesConfigAndPortFlags) {
  std::vector<std::string> args = {"exs2d_grounding", "--config=/tmp/x.yaml", "--port", "6000", "extra"};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  const CommandLineOptions options =
      ParseCommandLine(static_cast<int>(argv.size()), argv.data(), "test binary");
  EXPECT_EQ(options.config_path, "/tmp/x.yaml");
  ASSERT_TRUE(options.port.has_value());
  EXPECT_EQ(*options.port, 6000);
  EXPECT_THAT(options.positional, ElementsAre("extra"));
}

TEST(CommandLineTest, PortFlagOverridesEnvironment) {
  CommandLineOptions flags;
  flags.port = 7000;
  absl::StatusOr<ConfigReader> reader =
      LoadServiceConfig("grounding", flags, FakeEnv({{"EXS2D_GROUNDING_SERVER_PORT", "8080"}}));
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ(*reader->GetInt("server.port", 0, 65535), 7000);
}

TEST(CommandLineTest, NoFlagsMeansEnvironmentAndDefaults) {
  absl::StatusOr<ConfigReader> reader = LoadServiceConfig("grounding", CommandLineOptions{},
                                                          FakeEnv({{"EXS2D_GROUNDING_SERVER_PORT", "8080"}}));
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ(*reader->GetInt("server.port", 0, 65535), 8080);
}

TEST(CommandLineTest, ConfigPathFromEnvironmentIsRead) {
  absl::StatusOr<ConfigReader> reader = LoadServiceConfig(
      "grounding", CommandLineOptions{}, FakeEnv({{"EXS2D_GROUNDING_CONFIG", "/nope.yaml"}}));
  ASSERT_FALSE(reader.ok());
  EXPECT_THAT(std::string(reader.status().message()), HasSubstr("'/nope.yaml'"));
}

TEST(CommandLineTest, OutOfRangePortFlagIsRejected) {
  CommandLineOptions flags;
  flags.port = 70000;
  absl::StatusOr<ConfigReader> reader = LoadServiceConfig("grounding", flags, FakeEnv({}));
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(reader.status().message()), HasSubstr("--port"));
}

TEST(CommandLineDeathTest, ConfigErrorExitsWithCode2AndMessage) {
  EXPECT_EXIT(ExitWithConfigError("grounding", absl::InvalidArgumentError("config key 'server.port': bad")),
              ::testing::ExitedWithCode(kConfigErrorExitCode),
              "grounding: invalid configuration: config key 'server.port': bad");
}

}  // namespace
}  // namespace exs2d
