#include "services/orchestrator/store/task_store.h"

#include <unistd.h>

#include <cstdlib>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"

namespace exs2d::orchestrator {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

const absl::Time kT0 = absl::FromUnixSeconds(1'800'000'000);

v1::ExecuteTaskRequest Request(const std::string& instruction, const std::string& client_request_id = "") {
  v1::ExecuteTaskRequest request;
  request.set_instruction(instruction);
  request.set_client_request_id(client_request_id);
  return request;
}

v1::TaskEvent Event(const std::string& task_id, uint64_t sequence) {
  v1::TaskEvent event;
  event.set_task_id(task_id);
  event.set_sequence(sequence);
  event.mutable_round_planned()->set_round(static_cast<uint32_t>(sequence));
  return event;
}

std::string TempDbPath() {
  char dir[] = "/tmp/exs2d-store-XXXXXX";
  EXPECT_NE(mkdtemp(dir), nullptr);
  return absl::StrCat(dir, "/tasks.db");
}

TEST(TaskStoreTest, CreatesAndReadsBackATask) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok()) << store.status();
  auto created = (*store)->CreateTask("t1", Request("stack the blocks"), kT0);
  ASSERT_TRUE(created.ok()) << created.status();
  EXPECT_TRUE(created->created);
  auto task = (*store)->GetTask("t1");
  ASSERT_TRUE(task.ok());
  EXPECT_EQ(task->status(), v1::TASK_STATUS_QUEUED);
  EXPECT_EQ(task->request().instruction(), "stack the blocks");
  EXPECT_EQ((*store)->GetTask("nope").status().code(), absl::StatusCode::kNotFound);
}

TEST(TaskStoreTest, SameClientRequestIdNeverCreatesASecondTask) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->CreateTask("t1", Request("a", "req-42"), kT0).ok());
  auto again = (*store)->CreateTask("t2", Request("a", "req-42"), kT0 + absl::Seconds(1));
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->created);
  EXPECT_EQ(again->task.task_id(), "t1");
  EXPECT_EQ((*store)->GetTask("t2").status().code(), absl::StatusCode::kNotFound);
  // Tasks without a client id are always new.
  EXPECT_TRUE((*store)->CreateTask("t3", Request("b"), kT0)->created);
  EXPECT_TRUE((*store)->CreateTask("t4", Request("b"), kT0)->created);
}

TEST(TaskStoreTest, EventsMustFollowTheLastSequenceAndReplayAfterASequence) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->CreateTask("t1", Request("a"), kT0).ok());
  for (uint64_t s = 1; s <= 5; ++s) ASSERT_TRUE((*store)->AppendEvent(Event("t1", s)).ok());
  auto gap = (*store)->AppendEvent(Event("t1", 7));
  EXPECT_EQ(gap.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(gap.message(), HasSubstr("does not follow 5"));
  EXPECT_EQ((*store)->AppendEvent(Event("t1", 5)).code(), absl::StatusCode::kInvalidArgument);

  auto after = (*store)->ListEvents("t1", 3);
  ASSERT_TRUE(after.ok());
  ASSERT_EQ(after->size(), 2u);
  EXPECT_EQ((*after)[0].sequence(), 4u);
  EXPECT_EQ((*after)[1].round_planned().round(), 5u);
  EXPECT_EQ((*store)->GetTask("t1")->last_sequence(), 5u);
  EXPECT_EQ((*store)->ListEvents("ghost", 0).status().code(), absl::StatusCode::kNotFound);
}

TEST(TaskStoreTest, ListsNewestFirstInPagesAndFiltersByStatus) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  for (int i = 0; i < 7; ++i) {
    ASSERT_TRUE((*store)->CreateTask(absl::StrCat("t", i), Request("x"), kT0 + absl::Seconds(i)).ok());
  }
  v1::Task done = *(*store)->GetTask("t2");
  done.set_status(v1::TASK_STATUS_SUCCEEDED);
  ASSERT_TRUE((*store)->UpdateTask(done, kT0 + absl::Seconds(10)).ok());

  std::vector<std::string> seen;
  std::string token;
  int pages = 0;
  do {
    auto page = (*store)->ListTasks(3, token, v1::TASK_STATUS_UNSPECIFIED);
    ASSERT_TRUE(page.ok()) << page.status();
    for (const v1::Task& task : page->tasks) seen.push_back(task.task_id());
    token = page->next_page_token;
    ++pages;
  } while (!token.empty());
  EXPECT_EQ(pages, 3);
  EXPECT_THAT(seen, ElementsAre("t6", "t5", "t4", "t3", "t2", "t1", "t0"));

  auto succeeded = (*store)->ListTasks(10, "", v1::TASK_STATUS_SUCCEEDED);
  ASSERT_TRUE(succeeded.ok());
  ASSERT_EQ(succeeded->tasks.size(), 1u);
  EXPECT_EQ(succeeded->tasks[0].task_id(), "t2");

  EXPECT_EQ((*store)->ListTasks(10, "garbage!", v1::TASK_STATUS_UNSPECIFIED).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ((*store)->ListTasks(5000, "", v1::TASK_STATUS_UNSPECIFIED).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(TaskStoreTest, AReopenedStoreKeepsEveryRecordAndInterruptsRunningTasks) {
  const std::string path = TempDbPath();
  {
    auto store = TaskStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE((*store)->CreateTask("running", Request("a"), kT0).ok());
    ASSERT_TRUE((*store)->CreateTask("finished", Request("b"), kT0).ok());
    v1::Task running = *(*store)->GetTask("running");
    running.set_status(v1::TASK_STATUS_RUNNING);
    ASSERT_TRUE((*store)->UpdateTask(running, kT0).ok());
    v1::Task finished = *(*store)->GetTask("finished");
    finished.set_status(v1::TASK_STATUS_FAILED);
    ASSERT_TRUE((*store)->UpdateTask(finished, kT0).ok());
    ASSERT_TRUE((*store)->AppendEvent(Event("running", 1)).ok());
  }
  auto reopened = TaskStore::Open(path);
  ASSERT_TRUE(reopened.ok());
  auto interrupted = (*reopened)->InterruptUnfinished(kT0 + absl::Minutes(1), "orchestrator restarted");
  ASSERT_TRUE(interrupted.ok());
  EXPECT_THAT(*interrupted, ElementsAre("running"));
  EXPECT_EQ((*reopened)->GetTask("running")->status(), v1::TASK_STATUS_INTERRUPTED);
  EXPECT_EQ((*reopened)->GetTask("running")->status_message(), "orchestrator restarted");
  EXPECT_EQ((*reopened)->GetTask("finished")->status(), v1::TASK_STATUS_FAILED);
  // Its log now ends with TaskFinished(INTERRUPTED, reason), after the event it had.
  auto events = (*reopened)->ListEvents("running", 0);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 2u);
  EXPECT_TRUE((*events)[0].has_round_planned());
  ASSERT_TRUE((*events)[1].has_finished());
  EXPECT_EQ((*events)[1].sequence(), 2u);
  EXPECT_EQ((*events)[1].finished().status(), v1::TASK_STATUS_INTERRUPTED);
  EXPECT_EQ((*events)[1].finished().status_message(), "orchestrator restarted");
  EXPECT_EQ((*reopened)->GetTask("running")->last_sequence(), 2u);
  EXPECT_TRUE((*reopened)->ListEvents("finished", 0)->empty()) << "a finished task is left alone";
}

TEST(TaskStoreTest, ATaskInterruptedWhileQueuedGetsTaskAcceptedThenTaskFinished) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->CreateTask("queued", Request("assemble the kit"), kT0).ok());
  auto interrupted = (*store)->InterruptUnfinished(kT0 + absl::Seconds(5), "orchestrator restarted");
  ASSERT_TRUE(interrupted.ok()) << interrupted.status();
  EXPECT_THAT(*interrupted, ElementsAre("queued"));
  auto events = (*store)->ListEvents("queued", 0);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 2u);
  ASSERT_TRUE((*events)[0].has_accepted());
  EXPECT_EQ((*events)[0].sequence(), 1u);
  EXPECT_EQ((*events)[0].accepted().request().instruction(), "assemble the kit");
  ASSERT_TRUE((*events)[1].has_finished());
  EXPECT_EQ((*events)[1].finished().status(), v1::TASK_STATUS_INTERRUPTED);
  // A second start-up finds nothing left to interrupt and appends nothing.
  auto again = (*store)->InterruptUnfinished(kT0 + absl::Seconds(9), "orchestrator restarted");
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->empty());
  EXPECT_EQ((*store)->ListEvents("queued", 0)->size(), 2u);
}

TEST(TaskStoreTest, UnopenablePathIsUnavailable) {
  auto store = TaskStore::Open("/nonexistent-dir/for/sure/tasks.db");
  EXPECT_EQ(store.status().code(), absl::StatusCode::kUnavailable);
}

}  // namespace
}  // namespace exs2d::orchestrator
