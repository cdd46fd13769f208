#include "services/subtask_generator/backends/backend_factory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::subtask {
namespace {

using ::testing::ElementsAre;

TEST(BackendFactoryTest, RulesIsTheDefault) {
  auto backend = CreateSubtaskBackend(SubtaskGeneratorConfig{});
  ASSERT_TRUE(backend.ok()) << backend.status();
  EXPECT_EQ((*backend)->Name(), "rules");
}

TEST(BackendFactoryTest, VlmByName) {
  SubtaskGeneratorConfig config;
  config.backend = "vlm";
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  config.vlm.prompt_dir = std::string(root != nullptr ? root : ".") + "/services/subtask_generator/prompts";
  config.vlm.fallback_to_rules = true;
  auto backend = CreateSubtaskBackend(config);
  ASSERT_TRUE(backend.ok()) << backend.status();
  EXPECT_EQ((*backend)->Name(), "vlm");
}

TEST(BackendFactoryTest, UnknownNameNamesTheKeyAndListsTheKnownOnes) {
  SubtaskGeneratorConfig config;
  config.backend = "gpt";
  const auto backend = CreateSubtaskBackend(config);
  EXPECT_EQ(backend.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(backend.status().message(),
            "config key 'backend': unknown subtask backend 'gpt' (known: rules, vlm)");
}

TEST(BackendFactoryTest, UnknownNameInTheConfigFileIsRefusedWithTheSameError) {
  absl::StatusOr<ConfigReader> reader = ConfigReader::FromYamlString(
      "backend: gpt\n", "subtask_generator", [](const std::string&) { return absl::nullopt; });
  ASSERT_TRUE(reader.ok()) << reader.status();
  absl::StatusOr<std::string> name = SubtaskBackends().ReadName(*reader, "rules");
  EXPECT_EQ(name.status(), SubtaskBackends().CheckKnown("gpt"));
  EXPECT_THAT(SubtaskBackends().names(), ElementsAre("rules", "vlm"));
}

}  // namespace
}  // namespace exs2d::subtask
