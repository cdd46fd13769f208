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

TEST_F(LoggingTest, JsonFormatWritesOneEscapedObjectPerLineWithTheContextAsFields) {
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out_);
  absl::StatusOr<std::shared_ptr<spdlog::logger>> logger = CreateLogger("grounding", "info", {sink}, "json");
  ASSERT_TRUE(logger.ok()) << logger.status();
  {
    ScopedLogContext trace("trace_id", "4bf92f3577b34da6a3ce929d0e0e4736");
    ScopedLogContext task("task_id", "t-\"42\"");
    (*logger)->warn("refused: {}", "name \"x\"\\ line\nnext\x01");
  }
  (*logger)->info("plain");
  const std::string text = out_.str();
  const std::size_t newline = text.find('\n');
  ASSERT_NE(newline, std::string::npos);
  const std::string first = text.substr(0, newline);
  EXPECT_THAT(first, ::testing::MatchesRegex(R"(\{"time":"[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:]{8}\.[0-9]{3}Z",.*)"));
  EXPECT_THAT(first, HasSubstr(R"("service":"grounding","level":"warning","trace_id":"4bf92f3577b34da6a3ce929d0e0e4736","task_id":"t-\"42\"","msg":"refused: name \"x\"\\ line\nnext\u0001"})"));
  EXPECT_THAT(text.substr(newline + 1), HasSubstr(R"("level":"info","msg":"plain"})"));
  EXPECT_EQ(CreateLogger("grounding", "info", {sink}, "xml").status().code(), absl::StatusCode::kInvalidArgument);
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
