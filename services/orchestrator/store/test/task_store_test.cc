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

v1::ExecuteTaskRequest EpisodeRequest(size_t family_bytes) {
  v1::ExecuteTaskRequest request;
  request.mutable_sim_episode()->set_family(std::string(family_bytes, 'f'));
  return request;
}

absl::Status Finish(TaskStore& store, const std::string& task_id, absl::Time now) {
  absl::StatusOr<v1::Task> task = store.GetTask(task_id);
  if (!task.ok()) return task.status();
  task->set_status(v1::TASK_STATUS_SUCCEEDED);
  return store.UpdateTask(*task, now);
}

// Every page of a full listing; fails the test on an error.
std::vector<TaskPage> AllPages(TaskStore& store, uint32_t page_size) {
  std::vector<TaskPage> pages;
  std::string token;
  do {
    auto page = store.ListTasks(page_size, token, v1::TASK_STATUS_UNSPECIFIED);
    EXPECT_TRUE(page.ok()) << page.status();
    if (!page.ok()) break;
    token = page->next_page_token;
    pages.push_back(*std::move(page));
  } while (!token.empty() && pages.size() < 100);
  return pages;
}

int64_t PageBytes(const TaskPage& page) {
  v1::ListTasksResponse response;
  for (const v1::Task& task : page.tasks) *response.add_tasks() = task;
  response.set_next_page_token(page.next_page_token);
  return static_cast<int64_t>(response.ByteSizeLong());
}

// Issue 17: three records of 6 MB (stored before requests were bounded) made every ListTasks -- default page
// or page size 3 -- fail with "Sent message larger than max (18892838 vs. 16777216)".
TEST(TaskStoreTest, PoisonedRecordsNoLongerBreakListTasks) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE((*store)->CreateTask(absl::StrCat("big", i), EpisodeRequest(6 << 20), kT0 + absl::Seconds(i)).ok());
  }
  ASSERT_TRUE((*store)->CreateTask("small", Request("stack the blocks"), kT0 + absl::Seconds(5)).ok());
  const int64_t budget = TaskStoreOptions{}.max_page_bytes;
  for (uint32_t page_size : {0u, 3u}) {
    std::vector<TaskPage> pages = AllPages(**store, page_size);
    std::vector<std::string> seen;
    for (const TaskPage& page : pages) {
      EXPECT_LE(PageBytes(page), budget + 1024) << "a page must fit a message";
      for (const v1::Task& task : page.tasks) {
        seen.push_back(task.task_id());
        // A record too large for any page is listed without its request; GetTask still has it whole.
        EXPECT_EQ(task.request_omitted(), task.task_id() != "small");
        EXPECT_EQ(task.has_request(), task.task_id() == "small");
      }
    }
    EXPECT_THAT(seen, ElementsAre("small", "big2", "big1", "big0"));
  }
  auto whole = (*store)->GetTask("big1");
  ASSERT_TRUE(whole.ok());
  EXPECT_EQ(whole->request().sim_episode().family().size(), size_t{6} << 20);
  EXPECT_FALSE(whole->request_omitted());
}

TEST(TaskStoreTest, APageEndsBeforeItsBytesPassTheBudget) {
  TaskStoreOptions options;
  options.max_page_bytes = 1 << 20;
  auto store = TaskStore::Open(":memory:", options);
  ASSERT_TRUE(store.ok());
  const std::vector<std::pair<std::string, size_t>> tasks = {
      {"t1", 400 << 10}, {"t2", 400 << 10}, {"t3", 3 << 20}, {"t4", 400 << 10}, {"t5", 400 << 10}};
  for (size_t i = 0; i < tasks.size(); ++i) {
    ASSERT_TRUE((*store)->CreateTask(tasks[i].first, EpisodeRequest(tasks[i].second), kT0 + absl::Seconds(i)).ok());
  }
  std::vector<TaskPage> pages = AllPages(**store, 50);
  ASSERT_EQ(pages.size(), 2u);
  std::vector<std::vector<std::string>> ids;
  for (const TaskPage& page : pages) {
    EXPECT_LE(PageBytes(page), options.max_page_bytes + 1024);
    ids.emplace_back();
    for (const v1::Task& task : page.tasks) ids.back().push_back(task.task_id());
  }
  // t3 would push the first page past 1 MiB; alone it is over the budget, so it is listed without its
  // request, which leaves room for t2 and t1 on the same page.
  EXPECT_THAT(ids[0], ElementsAre("t5", "t4"));
  EXPECT_THAT(ids[1], ElementsAre("t3", "t2", "t1"));
  EXPECT_TRUE(pages[1].tasks[0].request_omitted());
  EXPECT_FALSE(pages[1].tasks[1].request_omitted());
}

// Issue 17: "WatchTask.after_sequence >= 2^63 replays every event (signed overflow)".
TEST(TaskStoreTest, AnAfterSequenceAboveInt64MaxReplaysNothing) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->CreateTask("t1", Request("a"), kT0).ok());
  for (uint64_t s = 1; s <= 3; ++s) ASSERT_TRUE((*store)->AppendEvent(Event("t1", s)).ok());
  for (uint64_t after : {uint64_t{1} << 63, ~uint64_t{0}, uint64_t{INT64_MAX}}) {
    auto events = (*store)->ListEvents("t1", after);
    ASSERT_TRUE(events.ok());
    EXPECT_TRUE(events->empty()) << after;
  }
  EXPECT_EQ((*store)->ListEvents("t1", 2)->size(), 1u);
}

TEST(TaskStoreTest, DeleteTaskRemovesAFinishedTaskAndItsEventsOnly) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->CreateTask("done", Request("a", "req-done"), kT0).ok());
  ASSERT_TRUE((*store)->CreateTask("queued", Request("b"), kT0).ok());
  for (uint64_t s = 1; s <= 3; ++s) ASSERT_TRUE((*store)->AppendEvent(Event("done", s)).ok());
  ASSERT_TRUE(Finish(**store, "done", kT0).ok());

  absl::Status running = (*store)->DeleteTask("queued");
  EXPECT_EQ(running.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(running.message(), HasSubstr("TASK_STATUS_QUEUED: cancel it"));
  EXPECT_EQ((*store)->DeleteTask("ghost").code(), absl::StatusCode::kNotFound);

  ASSERT_TRUE((*store)->DeleteTask("done").ok());
  EXPECT_EQ((*store)->GetTask("done").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ((*store)->ListEvents("done", 0).status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE((*store)->GetTask("queued").ok());
  // Its client_request_id is free again.
  auto again = (*store)->CreateTask("done2", Request("a", "req-done"), kT0);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->created);
}

TEST(TaskStoreTest, RetentionDeletesOldAndSurplusFinishedTasksButNeverUnfinishedOnes) {
  TaskStoreOptions options;
  options.retention.max_age = absl::Hours(24);
  options.retention.max_tasks = 3;
  auto store = TaskStore::Open(":memory:", options);
  ASSERT_TRUE(store.ok());
  // Day 0: an old finished task and an old task still queued.
  ASSERT_TRUE((*store)->CreateTask("old-done", Request("a"), kT0).ok());
  ASSERT_TRUE(Finish(**store, "old-done", kT0).ok());
  ASSERT_TRUE((*store)->CreateTask("old-queued", Request("a"), kT0).ok());
  // Day 2: five finished tasks.
  const absl::Time day2 = kT0 + absl::Hours(48);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE((*store)->CreateTask(absl::StrCat("d", i), Request("a"), day2 + absl::Seconds(i)).ok());
    ASSERT_TRUE(Finish(**store, absl::StrCat("d", i), day2 + absl::Seconds(i)).ok());
  }
  // CreateTask applies the policy as it goes; an explicit run finishes the job.
  auto deleted = (*store)->ApplyRetention(day2 + absl::Minutes(1));
  ASSERT_TRUE(deleted.ok()) << deleted.status();
  EXPECT_GE(*deleted, 1);  // old-done went by age, d0 and d1 as beyond the newest 3
  std::vector<std::string> left;
  for (const TaskPage& page : AllPages(**store, 50)) {
    for (const v1::Task& task : page.tasks) left.push_back(task.task_id());
  }
  EXPECT_THAT(left, ElementsAre("d4", "d3", "d2", "old-queued"));
}

TEST(TaskStoreTest, RetentionByBytesDeletesTheOldestFinishedTasks) {
  TaskStoreOptions options;
  options.retention.max_bytes = 600 << 10;
  auto store = TaskStore::Open(":memory:", options);
  ASSERT_TRUE(store.ok());
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE((*store)->CreateTask(absl::StrCat("t", i), EpisodeRequest(200 << 10), kT0 + absl::Seconds(i)).ok());
    ASSERT_TRUE(Finish(**store, absl::StrCat("t", i), kT0 + absl::Seconds(i)).ok());
  }
  ASSERT_TRUE((*store)->ApplyRetention(kT0 + absl::Seconds(10)).ok());
  EXPECT_LE(*(*store)->DatabaseBytes(), options.retention.max_bytes);
  EXPECT_EQ((*store)->GetTask("t0").status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE((*store)->GetTask("t5").ok());
}

TEST(TaskStoreTest, AFullDatabaseRefusesNewTasksButKeepsServingReads) {
  TaskStoreOptions options;
  options.max_database_bytes = 1 << 20;
  auto store = TaskStore::Open(":memory:", options);
  ASSERT_TRUE(store.ok());
  absl::Status refused;
  int created = 0;
  for (; created < 100; ++created) {
    auto result = (*store)->CreateTask(absl::StrCat("t", created), EpisodeRequest(100 << 10),
                                       kT0 + absl::Seconds(created));
    if (!result.ok()) {
      refused = result.status();
      break;
    }
  }
  ASSERT_LT(created, 100);
  EXPECT_GT(created, 5);
  EXPECT_EQ(refused.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(refused.message(), HasSubstr("task store is full"));
  EXPECT_THAT(refused.message(), HasSubstr("DeleteTask"));
  // Reads, events and idempotent replays go on.
  size_t listed = 0;
  for (const TaskPage& page : AllPages(**store, 0)) listed += page.tasks.size();
  EXPECT_EQ(listed, static_cast<size_t>(created));
  EXPECT_TRUE((*store)->GetTask("t0").ok());
  EXPECT_TRUE((*store)->AppendEvent(Event("t0", 1)).ok());
  // Deleting finished tasks frees room.
  for (int i = 0; i < created / 2; ++i) {
    ASSERT_TRUE(Finish(**store, absl::StrCat("t", i), kT0).ok());
    ASSERT_TRUE((*store)->DeleteTask(absl::StrCat("t", i)).ok());
  }
  EXPECT_TRUE((*store)->CreateTask("after", Request("a"), kT0 + absl::Hours(1)).ok());
}

TEST(TaskStoreTest, NonsenseOptionsAreRefused) {
  TaskStoreOptions options;
  options.max_page_bytes = 0;
  EXPECT_EQ(TaskStore::Open(":memory:", options).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::orchestrator
