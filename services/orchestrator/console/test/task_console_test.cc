#include "services/orchestrator/console/task_console.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <httplib.h>

#include <memory>
#include <string>
#include <utility>

#include "absl/time/time.h"
#include "nlohmann/json.hpp"

namespace exs2d::orchestrator::console {
namespace {

using ::testing::HasSubstr;

class TaskConsoleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto store = TaskStore::Open(":memory:");
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = std::move(*store);
    v1::ExecuteTaskRequest request;
    request.set_instruction("put the blocks in the bowls");
    ASSERT_TRUE(store_->CreateTask("t-1", request, absl::FromUnixSeconds(1700000000)).ok());
    v1::TaskEvent accepted;
    accepted.set_task_id("t-1");
    accepted.set_sequence(1);
    accepted.mutable_accepted()->set_instruction("put the blocks in the bowls");
    ASSERT_TRUE(store_->AppendEvent(accepted).ok());
    v1::TaskEvent captured;
    captured.set_task_id("t-1");
    captured.set_sequence(2);
    captured.mutable_observation_captured()->set_round(1);
    captured.mutable_observation_captured()->mutable_thumbnail()->set_data("\xff\xd8jpeg-bytes");
    ASSERT_TRUE(store_->AppendEvent(captured).ok());
    metrics::MetricsHttpOptions options;
    options.routes = ConsoleRoutes(store_.get());
    auto server = metrics::MetricsHttpServer::Start(&registry_, std::move(options));
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
  }

  metrics::MetricRegistry registry_;
  std::unique_ptr<TaskStore> store_;
  std::unique_ptr<metrics::MetricsHttpServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(TaskConsoleTest, ThePageIsServedAtTheRootAndLinksMetricsAndRecordings) {
  httplib::Result page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_THAT(page->get_header_value("Content-Type"), HasSubstr("text/html"));
  EXPECT_THAT(page->body, HasSubstr("Two-arm timeline"));
  EXPECT_THAT(page->body, HasSubstr("href=\"/metrics\""));
  EXPECT_THAT(page->body, HasSubstr("/recording?task_id="));
  // Metrics stay on the same port.
  httplib::Result metrics = client_->Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->status, 200);
}

TEST_F(TaskConsoleTest, TasksAndOneTaskAsJsonWithoutThumbnails) {
  httplib::Result tasks = client_->Get("/api/tasks");
  ASSERT_TRUE(tasks);
  ASSERT_EQ(tasks->status, 200) << tasks->body;
  const nlohmann::json list = nlohmann::json::parse(tasks->body);
  ASSERT_EQ(list["tasks"].size(), 1u);
  EXPECT_EQ(list["tasks"][0]["taskId"], "t-1");

  httplib::Result filtered = client_->Get("/api/tasks?status=SUCCEEDED");
  ASSERT_TRUE(filtered);
  EXPECT_EQ(nlohmann::json::parse(filtered->body)["tasks"].size(), 0u);

  httplib::Result detail = client_->Get("/api/task?task_id=t-1");
  ASSERT_TRUE(detail);
  ASSERT_EQ(detail->status, 200) << detail->body;
  const nlohmann::json task = nlohmann::json::parse(detail->body);
  EXPECT_EQ(task["task"]["instruction"], "put the blocks in the bowls");
  ASSERT_EQ(task["events"].size(), 2u);
  EXPECT_EQ(task["events"][1]["observationCaptured"]["round"], 1);
  EXPECT_FALSE(task["events"][1]["observationCaptured"].contains("thumbnail"));
}

TEST_F(TaskConsoleTest, ThumbnailIsTheJpegOfTheRound) {
  httplib::Result image = client_->Get("/api/thumbnail?task_id=t-1&round=1");
  ASSERT_TRUE(image);
  EXPECT_EQ(image->status, 200);
  EXPECT_EQ(image->get_header_value("Content-Type"), "image/jpeg");
  EXPECT_EQ(image->body, "\xff\xd8jpeg-bytes");
  httplib::Result missing = client_->Get("/api/thumbnail?task_id=t-1&round=7");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

TEST_F(TaskConsoleTest, BadParametersAre400NamingThemAndUnknownTasks404) {
  httplib::Result no_id = client_->Get("/api/task");
  ASSERT_TRUE(no_id);
  EXPECT_EQ(no_id->status, 400);
  EXPECT_THAT(no_id->body, HasSubstr("task_id"));
  httplib::Result bad_status = client_->Get("/api/tasks?status=BORED");
  ASSERT_TRUE(bad_status);
  EXPECT_EQ(bad_status->status, 400);
  EXPECT_THAT(bad_status->body, HasSubstr("status"));
  httplib::Result bad_limit = client_->Get("/api/tasks?limit=0");
  ASSERT_TRUE(bad_limit);
  EXPECT_EQ(bad_limit->status, 400);
  httplib::Result unknown = client_->Get("/api/task?task_id=t-nope");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  httplib::Result recording = client_->Get("/recording?task_id=t-1");
  ASSERT_TRUE(recording);
  EXPECT_EQ(recording->status, 404);  // no recorder installed in this process
}

}  // namespace
}  // namespace exs2d::orchestrator::console
