#include "services/orchestrator/recording/mcap_writer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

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

// The same messages in every layout: unchunked, chunked uncompressed, chunked zstd (the default), with
// chunks small enough that the messages spread over several.
class McapWriterLayoutTest : public ::testing::TestWithParam<McapWriter::Options> {};

TEST_P(McapWriterLayoutTest, EveryLayoutHoldsTheMessagesInOrderWithIndexesThatPointAtThem) {
  const McapWriter::Options options = GetParam();
  const std::string path = ::testing::TempDir() + "/layout.mcap";
  auto writer = McapWriter::Open(path, "exs2d test", options);
  ASSERT_TRUE(writer.ok()) << writer.status();
  const uint16_t schema = *(*writer)->AddSchema("pkg.Msg", "protobuf", "descriptor");
  const uint16_t a = *(*writer)->AddChannel(schema, "/a", "protobuf");
  std::vector<std::string> sent_a, sent_b;
  uint16_t b = 0;
  for (int i = 0; i < 40; ++i) {
    if (i == 10) b = *(*writer)->AddChannel(schema, "/b", "protobuf");  // a channel added mid-recording
    const std::string payload =
        "message " + std::to_string(i) + std::string(static_cast<std::size_t>(i), 'x');
    const bool on_b = i >= 10 && i % 3 == 0;
    ASSERT_TRUE((*writer)->WriteMessage(on_b ? b : a, 1000 + static_cast<uint64_t>(i), 0, payload).ok());
    (on_b ? sent_b : sent_a).push_back(payload);
  }
  ASSERT_TRUE((*writer)->Close().ok());

  const testing::ParsedMcap parsed = testing::ParseMcap(path);
  ASSERT_EQ(parsed.error, "");
  EXPECT_EQ(parsed.messages_by_topic.at("/a"), sent_a);
  EXPECT_EQ(parsed.messages_by_topic.at("/b"), sent_b);
  EXPECT_EQ(parsed.statistics_message_count, 40u);
  EXPECT_EQ(parsed.statistics_chunk_count, static_cast<uint64_t>(parsed.chunks));
  EXPECT_EQ(parsed.chunk_indexes, parsed.chunks);
  if (options.chunk_size_bytes == 0) {
    EXPECT_EQ(parsed.chunks, 0);
    return;
  }
  EXPECT_GE(parsed.chunks, 3) << "the messages spread over several chunks";
  EXPECT_EQ(parsed.message_index_entries, 40) << "every message is indexed";
  for (const std::string& compression : parsed.compressions) {
    EXPECT_EQ(compression, options.compression == McapWriter::Compression::kZstd ? "zstd" : "");
  }
}

INSTANTIATE_TEST_SUITE_P(Layouts, McapWriterLayoutTest,
                         ::testing::Values(McapWriter::Options{0, McapWriter::Compression::kNone, 3},
                                           McapWriter::Options{512, McapWriter::Compression::kNone, 3},
                                           McapWriter::Options{512, McapWriter::Compression::kZstd, 3}));

TEST(McapWriterTest, ADepthFrameIsStoredCompressedAndReadsBackByteForByte) {
  // A float depth image as the cell camera sends it (IMAGE_ENCODING_RAW_DEPTH_F32): a table plane with a
  // block on it, 640 x 480.
  std::string depth(640 * 480 * 4, '\0');
  for (int r = 0; r < 480; ++r) {
    for (int c = 0; c < 640; ++c) {
      const float z =
          (r > 200 && r < 260 && c > 300 && c < 360) ? 0.76f : 0.80f + 0.0001f * static_cast<float>(r);
      std::memcpy(&depth[static_cast<std::size_t>(r * 640 + c) * 4], &z, 4);
    }
  }
  const std::string path = ::testing::TempDir() + "/depth.mcap";
  auto writer = McapWriter::Open(path, "exs2d test");
  ASSERT_TRUE(writer.ok());
  const uint16_t channel = *(*writer)->AddChannel(0, "/camera/depth", "raw");
  ASSERT_TRUE((*writer)->WriteMessage(channel, 1, 1, depth).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  const testing::ParsedMcap parsed = testing::ParseMcap(path);
  ASSERT_EQ(parsed.error, "");
  EXPECT_EQ(parsed.messages_by_topic.at("/camera/depth"), (std::vector<std::string>{depth}));
  EXPECT_LT(parsed.compressed_bytes * 4, parsed.chunked_bytes) << "at least 4x smaller";
  EXPECT_LT((*writer)->bytes_written() * 4, depth.size());
}

TEST(McapWriterTest, OptionsOutOfRangeAreRefusedNamingTheField) {
  McapWriter::Options level;
  level.zstd_level = 0;
  absl::StatusOr<std::unique_ptr<McapWriter>> bad =
      McapWriter::Open(::testing::TempDir() + "/x.mcap", "t", level);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("zstd_level"), std::string::npos);
  McapWriter::Options chunk;
  chunk.chunk_size_bytes = uint64_t{1} << 30;
  bad = McapWriter::Open(::testing::TempDir() + "/x.mcap", "t", chunk);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("chunk_size_bytes"), std::string::npos);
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
