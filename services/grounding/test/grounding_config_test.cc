// The grounding config's backend name: one of GroundingBackends() (classical by default), an unknown one
// refused naming the key and the known backends, both when read and when a config built in code names it.
#include "services/grounding/grounding_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace exs2d::grounding {
namespace {

using ::testing::ElementsAre;

constexpr absl::string_view kUnknownBackendError =
    "config key 'backend': unknown grounding backend 'clasical' (known: classical, model, learned, oracle)";

absl::StatusOr<GroundingConfig> Read(absl::string_view yaml) {
  absl::StatusOr<ConfigReader> reader =
      ConfigReader::FromYamlString(yaml, "grounding", [](const std::string&) { return absl::nullopt; });
  if (!reader.ok()) return reader.status();
  return ReadGroundingConfig(*reader);
}

TEST(GroundingConfigTest, BackendsAreRegisteredByName) {
  EXPECT_THAT(GroundingBackends().names(), ElementsAre("classical", "model", "learned", "oracle"));
}

TEST(GroundingConfigTest, BackendDefaultsToClassicalAndReadsTheConfiguredName) {
  absl::StatusOr<GroundingConfig> defaulted = Read("limits: {max_queries: 8}\n");
  ASSERT_TRUE(defaulted.ok()) << defaulted.status();
  EXPECT_EQ(defaulted->backend, "classical");
  absl::StatusOr<GroundingConfig> oracle = Read("backend: oracle\n");
  ASSERT_TRUE(oracle.ok()) << oracle.status();
  EXPECT_EQ(oracle->backend, "oracle");
}

TEST(GroundingConfigTest, UnknownBackendIsRefusedWhenRead) {
  absl::StatusOr<GroundingConfig> config = Read("backend: clasical\n");
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(config.status().message(), kUnknownBackendError);
}

TEST(GroundingConfigTest, UnknownBackendIsRefusedWhenCreatedNotReplacedByClassical) {
  GroundingConfig config;
  config.backend = "clasical";
  absl::StatusOr<std::unique_ptr<Grounder>> grounder = CreateGrounder(config);
  EXPECT_EQ(grounder.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(grounder.status().message(), kUnknownBackendError);
}

TEST(GroundingConfigTest, ClassicalBackendIsBuiltByName) {
  absl::StatusOr<std::unique_ptr<Grounder>> grounder = CreateGrounder(GroundingConfig{});
  ASSERT_TRUE(grounder.ok()) << grounder.status();
  EXPECT_EQ((*grounder)->backend_name(), "classical");
}

}  // namespace
}  // namespace exs2d::grounding
