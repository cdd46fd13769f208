#include "common/tracing/trace_context.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace exs2d::tracing {
namespace {

constexpr char kExample[] = "00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01";

TEST(TraceContextTest, ParsesTheSpecExampleAndFormatsItBack) {
  absl::StatusOr<TraceContext> parsed = ParseTraceparent(kExample);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->trace_id, "4bf92f3577b34da6a3ce929d0e0e4736");
  EXPECT_EQ(parsed->span_id, "00f067aa0ba902b7");
  EXPECT_EQ(parsed->flags, 1);
  EXPECT_EQ(FormatTraceparent(*parsed), kExample);
  parsed = ParseTraceparent("00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-00");
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed->flags, 0);
}

TEST(TraceContextTest, RefusesMalformedHeadersNamingTraceparent) {
  const char* bad[] = {
      "",
      "00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7",       // no flags
      "00-4BF92F3577B34DA6A3CE929D0E0E4736-00f067aa0ba902b7-01",    // upper case
      "00-00000000000000000000000000000000-00f067aa0ba902b7-01",    // zero trace id
      "00-4bf92f3577b34da6a3ce929d0e0e4736-0000000000000000-01",    // zero parent id
      "ff-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01",    // version ff
      "00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01-x",  // version 00 with extra fields
      "00_4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01",    // wrong separator
      "00-4bf92f3577b34da6a3ce929d0e0e473g-00f067aa0ba902b7-01",    // not hex
  };
  for (const char* header : bad) {
    absl::StatusOr<TraceContext> parsed = ParseTraceparent(header);
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument) << header;
    EXPECT_NE(parsed.status().message().find("traceparent"), absl::string_view::npos) << header;
  }
}

TEST(TraceContextTest, ALaterVersionIsReadByItsFirstFields) {
  absl::StatusOr<TraceContext> parsed =
      ParseTraceparent("01-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01-what-comes-next");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->trace_id, "4bf92f3577b34da6a3ce929d0e0e4736");
}

TEST(TraceContextTest, NewTracesAreValidAndDistinctAndChildrenKeepTheTraceId) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const TraceContext trace = NewTrace();
    absl::StatusOr<TraceContext> reparsed = ParseTraceparent(FormatTraceparent(trace));
    ASSERT_TRUE(reparsed.ok()) << FormatTraceparent(trace);
    EXPECT_EQ(*reparsed, trace);
    EXPECT_TRUE(seen.insert(trace.trace_id).second);
    const TraceContext child = ChildSpan(trace);
    EXPECT_EQ(child.trace_id, trace.trace_id);
    EXPECT_NE(child.span_id, trace.span_id);
    EXPECT_EQ(child.flags, trace.flags);
  }
}

}  // namespace
}  // namespace exs2d::tracing
