#include "common/logging/logging.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <sstream>
#include <string>
#include <thread>

#include "common/logging/log_context.h"

namespace exs2d {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

class LoggingTest : public ::testing::Test {
 protected:
  std::shared_ptr<spdlog::logger> MakeLogger(absl::string_view level) {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out_);
    absl::StatusOr<std::shared_ptr<spdlog::logger>> logger = CreateLogger("grounding", level, {sink});
    EXPECT_TRUE(logger.ok()) << logger.status();
    return *logger;
  }
  std::ostringstream out_;
};

TEST_F(LoggingTest, EveryLineCarriesTheServiceNameAndLevel) {
  auto logger = MakeLogger("info");
  logger->info("hello {}", 42);
  EXPECT_THAT(out_.str(), HasSubstr("[grounding] [info] hello 42"));
}

TEST_F(LoggingTest, ScopedContextAppearsOnlyWhileAlive) {
  auto logger = MakeLogger("info");
  {
    ScopedLogContext task("task_id", "t-42");
    ScopedLogContext round("round", "3");
    logger->info("inside");
  }
  logger->info("outside");
  const std::string text = out_.str();
  EXPECT_THAT(text, HasSubstr("[info] [task_id=t-42 round=3] inside"));
  EXPECT_THAT(text, HasSubstr("[info] outside"));
  EXPECT_THAT(text, Not(HasSubstr("task_id=t-42 round=3] outside")));
  EXPECT_EQ(CurrentLogContext(), "");
}

TEST_F(LoggingTest, ContextIsPerThreadAndCanBeCarriedOver) {
  ScopedLogContext task("task_id", "t-1");
  const ScopedLogContext::Pairs snapshot = CurrentLogContextPairs();
  std::string seen_without;
  std::string seen_with;
  std::thread worker([&] {
    seen_without = CurrentLogContext();
    ScopedLogContext carried(snapshot);
    seen_with = CurrentLogContext();
  });
  worker.join();
  EXPECT_EQ(seen_without, "");
  EXPECT_EQ(seen_with, "task_id=t-1");
}

TEST_F(LoggingTest, LevelFiltersLowerLines) {
  auto logger = MakeLogger("warn");
  logger->info("quiet");
  logger->warn("loud");
  EXPECT_THAT(out_.str(), Not(HasSubstr("quiet")));
  EXPECT_THAT(out_.str(), HasSubstr("[warning] loud"));
}

TEST(LogLevelTest, ParsesKnownLevelsCaseInsensitively) {
  EXPECT_EQ(*ParseLogLevel("DEBUG"), spdlog::level::debug);
  EXPECT_EQ(*ParseLogLevel("warning"), spdlog::level::warn);
  EXPECT_EQ(*ParseLogLevel("error"), spdlog::level::err);
}

TEST(LogLevelTest, RejectsUnknownLevelAndEmptyName) {
  absl::StatusOr<spdlog::level::level_enum> bad = ParseLogLevel("loud");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("'loud'"));
  EXPECT_EQ(CreateLogger("", "info", {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(InitLoggingTest, InstallsTheDefaultLogger) {
  ASSERT_TRUE(InitLogging("coordinator", "debug").ok());
  EXPECT_EQ(spdlog::default_logger()->name(), "coordinator");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::debug);
  EXPECT_FALSE(InitLogging("coordinator", "nope").ok());
}

}  // namespace
}  // namespace exs2d
