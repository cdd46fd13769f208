#include "services/arm_gateway/backends/elephant/pro630_reply_reader.h"

#include "gtest/gtest.h"

namespace exs2d::arm_gateway::elephant {
namespace {

using State = Pro630ReplyReader::State;

TEST(Pro630ReplyReaderTest, WholeListReply) {
  Pro630ReplyReader reader("get_angles", ReplyShape::kBracketed);
  EXPECT_EQ(reader.Append("get_angles:[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]"), State::kComplete);
  EXPECT_EQ(reader.value(), "[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]");
  EXPECT_EQ(reader.discarded_bytes(), 0u);
}

TEST(Pro630ReplyReaderTest, ListSplitAcrossSegmentsEveryByte) {
  const std::string reply = "get_angles:[0.174058, 0.520382, -0.07874, 0.092855, 0.0, 0.030356]";
  Pro630ReplyReader reader("get_angles", ReplyShape::kBracketed);
  for (size_t i = 0; i + 1 < reply.size(); ++i) {
    EXPECT_EQ(reader.Append(reply.substr(i, 1)), State::kIncomplete) << "after byte " << i;
  }
  EXPECT_EQ(reader.Append(reply.substr(reply.size() - 1)), State::kComplete);
  EXPECT_EQ(reader.value(), "[0.174058, 0.520382, -0.07874, 0.092855, 0.0, 0.030356]");
}

TEST(Pro630ReplyReaderTest, MissingClosingBracketStaysIncomplete) {
  Pro630ReplyReader reader("get_angles", ReplyShape::kBracketed);
  EXPECT_EQ(reader.Append("get_angles:[1.0, 2.0, 3.0, 4.0, 5.0, 6.0"), State::kIncomplete);
  EXPECT_TRUE(reader.synced());
}

TEST(Pro630ReplyReaderTest, ResyncsPastGarbageAndStaleReplies) {
  Pro630ReplyReader reader("get_angles", ReplyShape::kBracketed);
  EXPECT_EQ(reader.Append("\x01\xffzz check_running:1set_angles:[ok]get_an"), State::kIncomplete);
  EXPECT_FALSE(reader.synced());
  EXPECT_EQ(reader.Append("gles:[1, 2, 3, 4, 5, 6]"), State::kComplete);
  EXPECT_EQ(reader.value(), "[1, 2, 3, 4, 5, 6]");
  EXPECT_EQ(reader.discarded_bytes(), std::string("\x01\xffzz check_running:1set_angles:[ok]").size());
}

TEST(Pro630ReplyReaderTest, TrailingBytesAfterTheReplyAreDiscarded) {
  Pro630ReplyReader reader("set_angles", ReplyShape::kBracketed);
  EXPECT_EQ(reader.Append("set_angles:[ok]junk"), State::kComplete);
  EXPECT_EQ(reader.value(), "[ok]");
  EXPECT_EQ(reader.discarded_bytes(), 4u);
}

TEST(Pro630ReplyReaderTest, FlagCompletesOnOneDigitEvenWhenSplit) {
  Pro630ReplyReader reader("check_running", ReplyShape::kFlag);
  EXPECT_EQ(reader.Append("check_running:"), State::kIncomplete);
  EXPECT_EQ(reader.Append("0"), State::kComplete);
  EXPECT_EQ(reader.value(), "0");
}

TEST(Pro630ReplyReaderTest, ErrorTextNeedsQuiet) {
  Pro630ReplyReader reader("set_angles", ReplyShape::kBracketed);
  EXPECT_EQ(reader.Append("set_angles:err"), State::kNeedsQuiet);
  EXPECT_EQ(reader.Append("or J2 out of range"), State::kNeedsQuiet);
  EXPECT_EQ(reader.value(), "error J2 out of range");
}

TEST(Pro630ReplyReaderTest, FlagCommandWithErrorTextNeedsQuiet) {
  Pro630ReplyReader reader("state_check", ReplyShape::kFlag);
  EXPECT_EQ(reader.Append("state_check:error not ready"), State::kNeedsQuiet);
}

TEST(Pro630ReplyReaderTest, SimilarNameDoesNotMatch) {
  // "set_angle:" (one joint) must not satisfy a wait for "set_angles:".
  Pro630ReplyReader reader("set_angles", ReplyShape::kBracketed);
  EXPECT_EQ(reader.Append("set_angle:[ok]"), State::kIncomplete);
  EXPECT_FALSE(reader.synced());
}

}  // namespace
}  // namespace exs2d::arm_gateway::elephant
