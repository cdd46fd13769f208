// BackendRegistry: names in registration order, the one unknown-name error (the config key, the kind, the
// name, every known name), ReadName's default and refusal, and Create calling the factory with its arguments.
#include "common/service/backend_registry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace exs2d {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

using NumberRegistry = BackendRegistry<std::unique_ptr<int>, int>;

NumberRegistry TwoBackends() {
  NumberRegistry registry("number backend", "backend");
  registry.Register("double", [](const int& x) -> absl::StatusOr<std::unique_ptr<int>> {
    return std::make_unique<int>(2 * x);
  });
  registry.Register("refuse", [](const int&) -> absl::StatusOr<std::unique_ptr<int>> {
    return absl::UnavailableError("refuse: not reachable");
  });
  return registry;
}

ConfigReader Parse(absl::string_view yaml) {
  absl::StatusOr<ConfigReader> reader =
      ConfigReader::FromYamlString(yaml, "test", [](const std::string&) { return absl::nullopt; });
  EXPECT_TRUE(reader.ok()) << reader.status();
  return *std::move(reader);
}

TEST(BackendRegistryTest, ListsNamesInRegistrationOrder) {
  EXPECT_THAT(TwoBackends().names(), ElementsAre("double", "refuse"));
}

TEST(BackendRegistryTest, CreateCallsTheNamedFactoryWithItsArguments) {
  absl::StatusOr<std::unique_ptr<int>> made = TwoBackends().Create("double", 21);
  ASSERT_TRUE(made.ok()) << made.status();
  EXPECT_EQ(**made, 42);
}

TEST(BackendRegistryTest, CreatePassesTheFactorysErrorThrough) {
  absl::StatusOr<std::unique_ptr<int>> made = TwoBackends().Create("refuse", 1);
  EXPECT_EQ(made.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(made.status().message(), HasSubstr("not reachable"));
}

TEST(BackendRegistryTest, UnknownNameNamesTheKeyTheKindAndEveryKnownName) {
  absl::StatusOr<std::unique_ptr<int>> made = TwoBackends().Create("tripple", 1);
  EXPECT_EQ(made.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(made.status().message(),
            "config key 'backend': unknown number backend 'tripple' (known: double, refuse)");
  EXPECT_EQ(TwoBackends().CheckKnown("tripple"), made.status());
  EXPECT_TRUE(TwoBackends().CheckKnown("refuse").ok());
}

TEST(BackendRegistryTest, ReadNameGivesTheDefaultWhenTheKeyIsAbsent) {
  ConfigReader reader = Parse("other: 1\n");
  absl::StatusOr<std::string> name = TwoBackends().ReadName(reader, "refuse");
  ASSERT_TRUE(name.ok()) << name.status();
  EXPECT_EQ(*name, "refuse");
}

TEST(BackendRegistryTest, ReadNameReadsTheConfiguredName) {
  ConfigReader reader = Parse("backend: double\n");
  absl::StatusOr<std::string> name = TwoBackends().ReadName(reader, "refuse");
  ASSERT_TRUE(name.ok()) << name.status();
  EXPECT_EQ(*name, "double");
}

TEST(BackendRegistryTest, ReadNameRefusesAnUnknownNameWithTheSameError) {
  ConfigReader reader = Parse("backend: tripple\n");
  absl::StatusOr<std::string> name = TwoBackends().ReadName(reader, "double");
  EXPECT_EQ(name.status(), TwoBackends().CheckKnown("tripple"));
}

TEST(BackendRegistryDeathTest, RegisteringANameTwiceAborts) {
  NumberRegistry registry = TwoBackends();
  EXPECT_DEATH(registry.Register("double", [](const int&) { return std::make_unique<int>(0); }),
               "number backend registry: 'double' registered twice");
}

}  // namespace
}  // namespace exs2d
