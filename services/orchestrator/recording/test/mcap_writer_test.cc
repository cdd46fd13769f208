#include "services/orchestrator/recording/mcap_writer.h"

#include <gtest/gtest.h>

#include <string>

#include "services/orchestrator/recording/test/mcap_test_reader.h"

namespace exs2d::orchestrator::recording {
namespace {

TEST(Crc32Test, MatchesTheIeeeCheckValueAndContinues) {
  EXPECT_EQ(Crc32("123456789"), 0xCBF43926u);  // the standard CRC-32 check value
  EXPECT_EQ(Crc32(""), 0u);
  EXPECT_EQ(Crc32("6789", Crc32("12345")), 0xCBF43926u);
}

TEST(McapWriterTest, WritesAValidFileWithSchemasChannelsMessagesAndSummary) {
  const std::string path = ::testing::TempDir() + "/writer_test.mcap";
  auto writer = McapWriter::Open(path, "exs2d test");
  ASSERT_TRUE(writer.ok()) << writer.status();
  absl::StatusOr<uint16_t> schema = (*writer)->AddSchema("pkg.Msg", "protobuf", std::string("\x0a\x01x", 3));
  ASSERT_TRUE(schema.ok());
  EXPECT_EQ(*schema, 1);
  absl::StatusOr<uint16_t> events = (*writer)->AddChannel(*schema, "/events", "protobuf", {{"k", "v"}});
  absl::StatusOr<uint16_t> raw = (*writer)->AddChannel(0, "/raw", "json");
  ASSERT_TRUE(events.ok() && raw.ok());
  EXPECT_EQ(*events, 1);
  EXPECT_EQ(*raw, 2);
  ASSERT_TRUE((*writer)->WriteMessage(*events, 2000, 2000, "one").ok());
  ASSERT_TRUE((*writer)->WriteMessage(*events, 1000, 1000, "two").ok());
  ASSERT_TRUE((*writer)->WriteMessage(*raw, 3000, 3000, "{}").ok());
  EXPECT_EQ((*writer)->WriteMessage(9, 1, 1, "x").code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ((*writer)->AddChannel(7, "/bad", "protobuf").status().code(), absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_EQ((*writer)->WriteMessage(*events, 1, 1, "late").code(), absl::StatusCode::kFailedPrecondition);

  const testing::ParsedMcap parsed = testing::ParseMcap(path);
  ASSERT_EQ(parsed.error, "");
  EXPECT_EQ(parsed.schema_names.at(1), "pkg.Msg");
  EXPECT_EQ(parsed.channel_topics.at(1), "/events");
  EXPECT_EQ(parsed.channel_schemas.at(2), 0);
  EXPECT_EQ(parsed.messages_by_topic.at("/events"), (std::vector<std::string>{"one", "two"}));
  EXPECT_EQ(parsed.messages_by_topic.at("/raw"), (std::vector<std::string>{"{}"}));
  EXPECT_EQ(parsed.statistics_message_count, 3u);
  // Statistics: time range over all messages, whatever their order.
  for (const testing::Record& r : parsed.records) {
    if (r.opcode != 0x0B) continue;
    const std::size_t times = 8 + 2 + 4 + 4 + 4 + 4;
    EXPECT_EQ(testing::ReadLe(r.content, times, 8), 1000u);
    EXPECT_EQ(testing::ReadLe(r.content, times + 8, 8), 3000u);
  }
}

TEST(McapWriterTest, AnEmptyRecordingIsStillValid) {
  const std::string path = ::testing::TempDir() + "/empty.mcap";
  auto writer = McapWriter::Open(path, "exs2d test");
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_EQ(testing::ParseMcap(path).error, "");
}

TEST(McapWriterTest, AnUnwritablePathIsInternal) {
  EXPECT_EQ(McapWriter::Open("/nonexistent-dir/x.mcap", "t").status().code(), absl::StatusCode::kInternal);
}

}  // namespace
}  // namespace exs2d::orchestrator::recording
