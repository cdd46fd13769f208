#include "services/subtask_generator/backends/vlm/model_reply.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::subtask {
namespace {

using ::testing::HasSubstr;

TEST(ExtractJsonObjectTest, BareFencedAndAfterReasoning) {
  for (const char* text : {
           R"({"subtasks": [1]})",
           "Here it is:\n```json\n{\"subtasks\": [1]}\n```\n",
           "```\n{\"subtasks\": [1]}\n```",
           "<think>Let me see {\"draft\": true}. Red goes first.</think>\n{\"subtasks\": [1]}",
           "The blocks {are} here. So the answer is {\"subtasks\": [1]} as required.",
           "okay, thinking without an opening tag</think>{\"subtasks\": [1]}",
       }) {
    const auto json = ExtractJsonObject(text, "subtasks");
    ASSERT_TRUE(json.ok()) << text << ": " << json.status();
    EXPECT_EQ((*json)["subtasks"][0], 1) << text;
  }
}

TEST(ExtractJsonObjectTest, PrefersTheObjectWithTheKeyAndTheLastOne) {
  const auto json = ExtractJsonObject("draft {\"subtasks\": [1]} then final {\"subtasks\": [2]} {\"x\": 1}", "subtasks");
  ASSERT_TRUE(json.ok()) << json.status();
  EXPECT_EQ((*json)["subtasks"][0], 2);
}

TEST(ExtractJsonObjectTest, ExplainsFailures) {
  EXPECT_THAT(ExtractJsonObject("", "subtasks").status().message(), HasSubstr("no answer"));
  EXPECT_THAT(ExtractJsonObject("<think>only thinking", "subtasks").status().message(), HasSubstr("no answer"));
  EXPECT_THAT(ExtractJsonObject("{\"subtasks\": [", "subtasks").status().message(), HasSubstr("not valid JSON"));
  EXPECT_THAT(ExtractJsonObject("{\"plan\": []}", "subtasks").status().message(), HasSubstr("no \"subtasks\""));
}

TEST(ParseChatCompletionTest, ReadsContentReasoningAndFinishReason) {
  const auto reply = ParseChatCompletion(
      R"({"choices": [{"message": {"role": "assistant", "content": [{"type": "text", "text": "a"}, {"type": "text", "text": "b"}], "reasoning_content": "r"}, "finish_reason": "length"}]})");
  ASSERT_TRUE(reply.ok()) << reply.status();
  EXPECT_EQ(reply->content, "ab");
  EXPECT_EQ(reply->reasoning, "r");
  EXPECT_EQ(reply->finish_reason, "length");
}

TEST(ParseChatCompletionTest, BothErrorShapes) {
  EXPECT_EQ(ErrorMessageOf(R"({"error": {"message": "rate limited", "type": "rate_limit", "code": 429}})"),
            "rate limited (429)");
  EXPECT_EQ(ErrorMessageOf(R"({"object": "error", "message": "model not found", "code": 404})"),
            "model not found (404)");
  EXPECT_EQ(ErrorMessageOf(R"({"choices": []})"), "");
  EXPECT_THAT(ParseChatCompletion(R"({"object": "error", "message": "boom", "code": 500})").status().message(),
              HasSubstr("boom"));
  EXPECT_EQ(ParseChatCompletion("not json").status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(ParseChatCompletion(R"({"choices": []})").status().code(), absl::StatusCode::kUnavailable);
}

TEST(StripReasoningTest, RemovesThinkBlocks) {
  EXPECT_EQ(StripReasoning("<think>a</think> b <think>c</think> d"), "b  d");
  EXPECT_EQ(StripReasoning("x</think>y"), "y");
  EXPECT_EQ(StripReasoning("plain"), "plain");
}

}  // namespace
}  // namespace exs2d::subtask
