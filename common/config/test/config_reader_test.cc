#include "common/config/config_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <string>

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

ConfigReader Parse(absl::string_view yaml, std::map<std::string, std::string> env = {}) {
  absl::StatusOr<ConfigReader> reader = ConfigReader::FromYamlString(yaml, "grounding", FakeEnv(env));
  EXPECT_TRUE(reader.ok()) << reader.status();
  return *std::move(reader);
}

TEST(ConfigReaderTest, ReadsTypedValuesFromNestedKeys) {
  ConfigReader reader = Parse(R"(
server:
  port: 50053
  host: 127.0.0.1
ratio: 0.25
enabled: yes
backend: classical
tags: [a, b]
arms:
  - name: left
  - name: right
)");
  EXPECT_EQ(*reader.GetInt("server.port", 0, 65535), 50053);
  EXPECT_EQ(*reader.GetString("server.host"), "127.0.0.1");
  EXPECT_DOUBLE_EQ(*reader.GetDouble("ratio", 0.0, 1.0), 0.25);
  EXPECT_TRUE(*reader.GetBool("enabled"));
  EXPECT_EQ(*reader.GetEnum("backend", {"classical", "model"}), "classical");
  EXPECT_THAT(*reader.GetStringList("tags"), ElementsAre("a", "b"));
  ASSERT_EQ(*reader.GetSequenceSize("arms"), 2);
  EXPECT_EQ(*reader.GetString("arms.0.name"), "left");
  EXPECT_EQ(*reader.GetString("arms.1.name"), "right");
  EXPECT_TRUE(reader.CheckAllKeysUsed().ok()) << reader.CheckAllKeysUsed();
}

TEST(ConfigReaderTest, WrongTypeNamesTheKeyAndTheValue) {
  ConfigReader reader = Parse("server:\n  port: abc\n");
  absl::StatusOr<int64_t> port = reader.GetInt("server.port", 0, 65535);
  ASSERT_FALSE(port.ok());
  EXPECT_EQ(port.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(port.status().message(),
            "config key 'server.port': expected an integer in [0, 65535], got 'abc'");
}

TEST(ConfigReaderTest, OutOfRangeIsRejected) {
  ConfigReader reader = Parse("server:\n  port: 70000\nratio: 1.5\n");
  EXPECT_EQ(reader.GetInt("server.port", 0, 65535).status().message(),
            "config key 'server.port': expected an integer in [0, 65535], got '70000'");
  EXPECT_THAT(std::string(reader.GetDouble("ratio", 0.0, 1.0).status().message()),
              HasSubstr("expected a number in [0, 1], got '1.5'"));
}

TEST(ConfigReaderTest, MissingRequiredKeyNamesItsEnvironmentVariable) {
  ConfigReader reader = Parse("server: {}\n");
  absl::StatusOr<std::string> backend = reader.GetString("backend");
  ASSERT_FALSE(backend.ok());
  EXPECT_EQ(backend.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(backend.status().message()),
              HasSubstr("config key 'backend': required but missing"));
  EXPECT_THAT(std::string(backend.status().message()), HasSubstr("EXS2D_GROUNDING_BACKEND"));
}

TEST(ConfigReaderTest, DefaultAppliesOnlyWhenNoSourceHasTheKey) {
  ConfigReader reader = Parse("a: 3\n");
  EXPECT_EQ(*reader.GetInt("a", 0, 10, 7), 3);
  EXPECT_EQ(*reader.GetInt("b", 0, 10, 7), 7);
}

TEST(ConfigReaderTest, MapWhereScalarExpectedIsRejected) {
  ConfigReader reader = Parse("server:\n  port:\n    x: 1\n");
  EXPECT_EQ(reader.GetInt("server.port", 0, 65535).status().message(),
            "config key 'server.port': expected an integer in [0, 65535], got a map");
}

TEST(ConfigReaderTest, EnvironmentOverridesFileAndDefault) {
  ConfigReader reader = Parse("server:\n  port: 1\n", {{"EXS2D_GROUNDING_SERVER_PORT", "8080"},
                                                       {"EXS2D_GROUNDING_TAGS", "x, y"},
                                                       {"EXS2D_GROUNDING_ONLY_IN_ENV", "true"}});
  EXPECT_EQ(*reader.GetInt("server.port", 0, 65535), 8080);
  EXPECT_THAT(*reader.GetStringList("tags"), ElementsAre("x", "y"));
  EXPECT_TRUE(*reader.GetBool("only_in_env", false));
}

TEST(ConfigReaderTest, BadEnvironmentValueNamesTheVariable) {
  ConfigReader reader = Parse("", {{"EXS2D_GROUNDING_SERVER_PORT", "abc"}});
  EXPECT_EQ(reader.GetInt("server.port", 0, 65535, 50051).status().message(),
            "config key 'server.port' (from environment variable EXS2D_GROUNDING_SERVER_PORT): expected an "
            "integer in [0, 65535], got 'abc'");
}

TEST(ConfigReaderTest, OverrideBeatsEnvironment) {
  ConfigReader reader = Parse("", {{"EXS2D_GROUNDING_SERVER_PORT", "8080"}});
  reader.SetOverride("server.port", "9090", "--port");
  EXPECT_EQ(*reader.GetInt("server.port", 0, 65535), 9090);
  reader.SetOverride("server.port", "-1", "--port");
  EXPECT_THAT(std::string(reader.GetInt("server.port", 0, 65535).status().message()),
              HasSubstr("(from --port)"));
}

TEST(ConfigReaderTest, EnvVarNameMapping) {
  ConfigReader reader = ConfigReader::Empty("arm_gateway", FakeEnv({}));
  EXPECT_EQ(reader.EnvVarName("server.port"), "EXS2D_ARM_GATEWAY_SERVER_PORT");
  EXPECT_EQ(reader.EnvVarName("arms.1.base-frame"), "EXS2D_ARM_GATEWAY_ARMS_1_BASE_FRAME");
}

TEST(ConfigReaderTest, UnknownKeyIsReported) {
  ConfigReader reader = Parse("server:\n  prot: 1\n  port: 2\n");
  ASSERT_TRUE(reader.GetInt("server.port", 0, 65535).ok());
  absl::Status unused = reader.CheckAllKeysUsed();
  EXPECT_EQ(unused.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(unused.message()), HasSubstr("config key 'server.prot': unknown key"));
}

TEST(ConfigReaderTest, UnreadSequenceElementFieldIsReported) {
  ConfigReader reader = Parse("arms:\n  - name: left\n    colour: red\n");
  ASSERT_EQ(*reader.GetSequenceSize("arms"), 1);
  ASSERT_TRUE(reader.GetString("arms.0.name").ok());
  EXPECT_THAT(std::string(reader.CheckAllKeysUsed().message()), HasSubstr("'arms.0.colour'"));
}

TEST(ConfigReaderTest, EnumAndBoolRejectOtherValues) {
  ConfigReader reader = Parse("backend: magic\nflag: maybe\n");
  EXPECT_EQ(reader.GetEnum("backend", {"classical", "model"}).status().message(),
            "config key 'backend': expected one of [classical, model], got 'magic'");
  EXPECT_THAT(std::string(reader.GetBool("flag").status().message()), HasSubstr("expected a boolean"));
}

TEST(ConfigReaderTest, BadYamlReportsLine) {
  absl::StatusOr<ConfigReader> reader =
      ConfigReader::FromYamlString("a: [1, 2\nb: 3\n", "grounding", FakeEnv({}), "bad.yaml");
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(reader.status().message()),
              HasSubstr("config file 'bad.yaml': YAML error at line"));
}

TEST(ConfigReaderTest, TopLevelMustBeAMap) {
  absl::StatusOr<ConfigReader> reader = ConfigReader::FromYamlString("- a\n- b\n", "grounding", FakeEnv({}));
  ASSERT_FALSE(reader.ok());
  EXPECT_THAT(std::string(reader.status().message()), HasSubstr("top level must be a map"));
}

TEST(ConfigReaderTest, MissingFileIsInvalidArgument) {
  absl::StatusOr<ConfigReader> reader =
      ConfigReader::FromFile("/nonexistent/exs2d.yaml", "grounding", FakeEnv({}));
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(reader.status().message()), HasSubstr("'/nonexistent/exs2d.yaml': cannot read"));
}

TEST(ConfigReaderTest, ReadsFromFile) {
  const std::string path = ::testing::TempDir() + "/config_reader_test.yaml";
  {
    std::ofstream out(path);
    out << "server:\n  port: 4242\n";
  }
  absl::StatusOr<ConfigReader> reader = ConfigReader::FromFile(path, "grounding", FakeEnv({}));
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ(*reader->GetInt("server.port", 0, 65535), 4242);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace exs2d
