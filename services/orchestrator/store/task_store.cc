#include "services/orchestrator/store/task_store.h"

#include <sqlite3.h>

#include <set>
#include <utility>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/status/status_macros.h"
#include "google/protobuf/util/time_util.h"

namespace exs2d::orchestrator {
namespace {

using google::protobuf::util::TimeUtil;

constexpr char kSchema[] = R"sql(
CREATE TABLE IF NOT EXISTS tasks (
  task_id           TEXT PRIMARY KEY,
  client_request_id TEXT UNIQUE,
  status            INTEGER NOT NULL,
  create_time_us    INTEGER NOT NULL,
  record            BLOB NOT NULL
);
CREATE INDEX IF NOT EXISTS tasks_by_time ON tasks (create_time_us DESC, task_id DESC);
CREATE TABLE IF NOT EXISTS events (
  task_id  TEXT NOT NULL,
  sequence INTEGER NOT NULL,
  record   BLOB NOT NULL,
  PRIMARY KEY (task_id, sequence)
);
)sql";

// RAII wrapper for a prepared statement.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    status_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  absl::Status ok() const {
    if (status_ == SQLITE_OK) return absl::OkStatus();
    return absl::InternalError(absl::StrCat("sqlite prepare: ", sqlite3_errmsg(db_)));
  }
  void BindText(int index, const std::string& value) {
    sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
  }
  void BindNullableText(int index, const std::string& value) {
    if (value.empty()) {
      sqlite3_bind_null(stmt_, index);
    } else {
      BindText(index, value);
    }
  }
  void BindInt(int index, int64_t value) { sqlite3_bind_int64(stmt_, index, value); }
  void BindBlob(int index, const std::string& value) {
    sqlite3_bind_blob(stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
  }
  // SQLITE_ROW, SQLITE_DONE or an error code.
  int Step() { return sqlite3_step(stmt_); }
  std::string ColumnBlob(int column) {
    const void* data = sqlite3_column_blob(stmt_, column);
    const int size = sqlite3_column_bytes(stmt_, column);
    return data == nullptr ? std::string() : std::string(static_cast<const char*>(data), size);
  }
  int64_t ColumnInt(int column) { return sqlite3_column_int64(stmt_, column); }
  sqlite3_stmt* raw() { return stmt_; }
  std::string ColumnText(int column) {
    const unsigned char* text = sqlite3_column_text(stmt_, column);
    return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text));
  }
  absl::Status Error(absl::string_view what) const {
    return absl::InternalError(absl::StrCat("sqlite ", what, ": ", sqlite3_errmsg(db_)));
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int status_;
};

absl::StatusOr<v1::Task> ParseTask(const std::string& blob) {
  v1::Task task;
  if (!task.ParseFromString(blob)) return absl::InternalError("stored task record does not parse");
  return task;
}

int64_t Micros(absl::Time time) { return absl::ToUnixMicros(time); }

std::string PageToken(int64_t create_time_us, const std::string& task_id) {
  return absl::WebSafeBase64Escape(absl::StrCat(create_time_us, ":", task_id));
}

absl::Status ParsePageToken(const std::string& token, int64_t* create_time_us, std::string* task_id) {
  std::string decoded;
  if (!absl::WebSafeBase64Unescape(token, &decoded)) {
    return absl::InvalidArgumentError("page_token: not a token returned by ListTasks");
  }
  std::pair<std::string, std::string> parts = absl::StrSplit(decoded, absl::MaxSplits(':', 1));
  if (parts.second.empty() || !absl::SimpleAtoi(parts.first, create_time_us)) {
    return absl::InvalidArgumentError("page_token: not a token returned by ListTasks");
  }
  *task_id = parts.second;
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<TaskStore>> TaskStore::Open(const std::string& path, TaskStoreOptions options) {
  if (options.max_page_bytes <= 0 || options.max_database_bytes < 0 || options.retention.max_tasks < 0 ||
      options.retention.max_bytes < 0 || options.retention.max_age <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError(
        "task store: max_page_bytes must be positive; max_database_bytes, retention.max_tasks and "
        "retention.max_bytes not negative; retention.max_age positive");
  }
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE |
                                                        SQLITE_OPEN_FULLMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    std::string message = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return absl::UnavailableError(absl::StrCat("cannot open task store \"", path, "\": ", message));
  }
  sqlite3_busy_timeout(db, 5000);
  std::unique_ptr<TaskStore> store(new TaskStore(db, options));
  absl::MutexLock lock(&store->mutex_);
  // WAL keeps readers (other processes, backups) off the writer's path; NORMAL sync is durable across
  // process crashes, which is what a restarted orchestrator needs.
  RETURN_IF_ERROR(store->Exec("PRAGMA journal_mode=WAL;"));
  RETURN_IF_ERROR(store->Exec("PRAGMA synchronous=NORMAL;"));
  RETURN_IF_ERROR(store->Exec(kSchema));
  return store;
}

TaskStore::~TaskStore() {
  absl::MutexLock lock(&mutex_);
  sqlite3_close(db_);
}

absl::Status TaskStore::Exec(const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    return absl::InternalError(absl::StrCat("sqlite: ", message));
  }
  return absl::OkStatus();
}

absl::StatusOr<CreateTaskResult> TaskStore::CreateTask(const std::string& task_id,
                                                       const v1::ExecuteTaskRequest& request, absl::Time now) {
  absl::MutexLock lock(&mutex_);
  if (!request.client_request_id().empty()) {
    Statement find(db_, "SELECT record FROM tasks WHERE client_request_id = ?1;");
    RETURN_IF_ERROR(find.ok());
    find.BindText(1, request.client_request_id());
    if (find.Step() == SQLITE_ROW) {
      ASSIGN_OR_RETURN(v1::Task existing, ParseTask(find.ColumnBlob(0)));
      return CreateTaskResult{std::move(existing), false};
    }
  }
  RETURN_IF_ERROR(ApplyRetentionLocked(now).status());
  if (options_.max_database_bytes > 0) {
    ASSIGN_OR_RETURN(const int64_t used, DatabaseBytesLocked());
    if (used >= options_.max_database_bytes) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "task store is full (", used, " of ", options_.max_database_bytes,
          " bytes in use): delete finished tasks (DeleteTask), tighten store.retention or raise "
          "store.max_database_bytes"));
    }
  }
  v1::Task task;
  task.set_task_id(task_id);
  task.set_client_request_id(request.client_request_id());
  *task.mutable_request() = request;
  task.set_status(v1::TASK_STATUS_QUEUED);
  task.set_instruction(request.instruction());
  *task.mutable_create_time() = TimeUtil::MicrosecondsToTimestamp(Micros(now));
  *task.mutable_update_time() = task.create_time();

  Statement insert(db_,
                   "INSERT INTO tasks (task_id, client_request_id, status, create_time_us, record) "
                   "VALUES (?1, ?2, ?3, ?4, ?5);");
  RETURN_IF_ERROR(insert.ok());
  insert.BindText(1, task_id);
  insert.BindNullableText(2, request.client_request_id());
  insert.BindInt(3, task.status());
  insert.BindInt(4, Micros(now));
  insert.BindBlob(5, task.SerializeAsString());
  if (insert.Step() != SQLITE_DONE) return insert.Error("insert task");
  return CreateTaskResult{std::move(task), true};
}

absl::StatusOr<v1::Task> TaskStore::GetTaskLocked(const std::string& task_id) {
  Statement select(db_, "SELECT record FROM tasks WHERE task_id = ?1;");
  RETURN_IF_ERROR(select.ok());
  select.BindText(1, task_id);
  if (select.Step() != SQLITE_ROW) return absl::NotFoundError(absl::StrCat("no task \"", task_id, "\""));
  return ParseTask(select.ColumnBlob(0));
}

absl::StatusOr<v1::Task> TaskStore::GetTask(const std::string& task_id) {
  absl::MutexLock lock(&mutex_);
  return GetTaskLocked(task_id);
}

absl::Status TaskStore::AppendEvent(const v1::TaskEvent& event) {
  absl::MutexLock lock(&mutex_);
  ASSIGN_OR_RETURN(v1::Task task, GetTaskLocked(event.task_id()));
  if (event.sequence() != task.last_sequence() + 1) {
    return absl::InvalidArgumentError(absl::StrCat("event sequence ", event.sequence(), " for task ",
                                                   event.task_id(), " does not follow ", task.last_sequence()));
  }
  task.set_last_sequence(event.sequence());
  *task.mutable_update_time() = event.time();
  RETURN_IF_ERROR(Exec("BEGIN IMMEDIATE;"));
  Statement insert(db_, "INSERT INTO events (task_id, sequence, record) VALUES (?1, ?2, ?3);");
  Statement update(db_, "UPDATE tasks SET record = ?2 WHERE task_id = ?1;");
  absl::Status status = insert.ok();
  if (status.ok()) status = update.ok();
  if (status.ok()) {
    insert.BindText(1, event.task_id());
    insert.BindInt(2, static_cast<int64_t>(event.sequence()));
    insert.BindBlob(3, event.SerializeAsString());
    if (insert.Step() != SQLITE_DONE) status = insert.Error("insert event");
  }
  if (status.ok()) {
    update.BindText(1, event.task_id());
    update.BindBlob(2, task.SerializeAsString());
    if (update.Step() != SQLITE_DONE) status = update.Error("update task");
  }
  if (!status.ok()) {
    Exec("ROLLBACK;").IgnoreError();
    return status;
  }
  return Exec("COMMIT;");
}

absl::Status TaskStore::UpdateTask(const v1::Task& update, absl::Time now) {
  absl::MutexLock lock(&mutex_);
  ASSIGN_OR_RETURN(v1::Task task, GetTaskLocked(update.task_id()));
  task.set_status(update.status());
  task.set_status_message(update.status_message());
  *task.mutable_metrics() = update.metrics();
  task.set_world_id(update.world_id());
  task.set_instruction(update.instruction());
  *task.mutable_subtask_outcomes() = update.subtask_outcomes();
  *task.mutable_update_time() = TimeUtil::MicrosecondsToTimestamp(Micros(now));
  Statement statement(db_, "UPDATE tasks SET status = ?2, record = ?3 WHERE task_id = ?1;");
  RETURN_IF_ERROR(statement.ok());
  statement.BindText(1, task.task_id());
  statement.BindInt(2, task.status());
  statement.BindBlob(3, task.SerializeAsString());
  if (statement.Step() != SQLITE_DONE) return statement.Error("update task");
  return absl::OkStatus();
}

absl::StatusOr<std::vector<v1::TaskEvent>> TaskStore::ListEvents(const std::string& task_id,
                                                                 uint64_t after_sequence) {
  absl::MutexLock lock(&mutex_);
  RETURN_IF_ERROR(GetTaskLocked(task_id).status());
  std::vector<v1::TaskEvent> events;
  // Sequences are SQLite INTEGERs (signed 64-bit): nothing is stored above INT64_MAX, and the cast below
  // would turn such a bound negative and replay everything.
  if (after_sequence > static_cast<uint64_t>(INT64_MAX)) return events;
  Statement select(db_,
                   "SELECT record FROM events WHERE task_id = ?1 AND sequence > ?2 ORDER BY sequence ASC;");
  RETURN_IF_ERROR(select.ok());
  select.BindText(1, task_id);
  select.BindInt(2, static_cast<int64_t>(after_sequence));
  int rc;
  while ((rc = select.Step()) == SQLITE_ROW) {
    v1::TaskEvent event;
    if (!event.ParseFromString(select.ColumnBlob(0))) return absl::InternalError("stored event does not parse");
    events.push_back(std::move(event));
  }
  if (rc != SQLITE_DONE) return select.Error("list events");
  return events;
}

absl::StatusOr<TaskPage> TaskStore::ListTasks(uint32_t page_size, const std::string& page_token,
                                              v1::TaskStatus status_filter) {
  if (page_size == 0) page_size = 50;
  if (page_size > 1000) {
    return absl::InvalidArgumentError(absl::StrCat("page_size: at most 1000, got ", page_size));
  }
  int64_t after_time = INT64_MAX;
  std::string after_id;
  if (!page_token.empty()) RETURN_IF_ERROR(ParsePageToken(page_token, &after_time, &after_id));

  absl::MutexLock lock(&mutex_);
  // Keyset pagination on (create_time_us, task_id), newest first: stable while tasks are being added.
  Statement select(db_,
                   "SELECT record, create_time_us, task_id FROM tasks "
                   "WHERE (?1 = 0 OR status = ?1) AND "
                   "      (create_time_us < ?2 OR (create_time_us = ?2 AND task_id < ?3)) "
                   "ORDER BY create_time_us DESC, task_id DESC LIMIT ?4;");
  RETURN_IF_ERROR(select.ok());
  select.BindInt(1, status_filter);
  select.BindInt(2, after_time);
  select.BindText(3, page_token.empty() ? std::string("\xff") : after_id);
  select.BindInt(4, static_cast<int64_t>(page_size) + 1);
  TaskPage page;
  int64_t last_time = 0;
  std::string last_id;
  int64_t page_bytes = 0;
  int rc;
  while ((rc = select.Step()) == SQLITE_ROW) {
    // The record's size before parsing: a page ends before it would pass max_page_bytes.
    const int64_t record_bytes = sqlite3_column_bytes(select.raw(), 0);
    if (page.tasks.size() == page_size || (!page.tasks.empty() && page_bytes + record_bytes > options_.max_page_bytes)) {
      page.next_page_token = PageToken(last_time, last_id);
      break;
    }
    ASSIGN_OR_RETURN(v1::Task task, ParseTask(select.ColumnBlob(0)));
    if (record_bytes > options_.max_page_bytes) {
      // Alone it would still not fit: list it without its request (GetTask returns the whole record).
      task.clear_request();
      task.set_request_omitted(true);
    }
    page_bytes += static_cast<int64_t>(task.ByteSizeLong());
    last_time = select.ColumnInt(1);
    last_id = select.ColumnText(2);
    page.tasks.push_back(std::move(task));
  }
  if (rc != SQLITE_DONE && rc != SQLITE_ROW) return select.Error("list tasks");
  return page;
}

absl::StatusOr<int64_t> TaskStore::PragmaInt(const char* sql) {
  Statement pragma(db_, sql);
  RETURN_IF_ERROR(pragma.ok());
  if (pragma.Step() != SQLITE_ROW) return pragma.Error(sql);
  return pragma.ColumnInt(0);
}

absl::StatusOr<int64_t> TaskStore::DatabaseBytesLocked() {
  ASSIGN_OR_RETURN(const int64_t pages, PragmaInt("PRAGMA page_count;"));
  ASSIGN_OR_RETURN(const int64_t free_pages, PragmaInt("PRAGMA freelist_count;"));
  ASSIGN_OR_RETURN(const int64_t page_size, PragmaInt("PRAGMA page_size;"));
  return (pages - free_pages) * page_size;
}

absl::StatusOr<int64_t> TaskStore::DatabaseBytes() {
  absl::MutexLock lock(&mutex_);
  return DatabaseBytesLocked();
}

absl::Status TaskStore::DeleteTaskLocked(const std::string& task_id) {
  RETURN_IF_ERROR(Exec("BEGIN IMMEDIATE;"));
  Statement events(db_, "DELETE FROM events WHERE task_id = ?1;");
  Statement task(db_, "DELETE FROM tasks WHERE task_id = ?1;");
  absl::Status status = events.ok();
  if (status.ok()) status = task.ok();
  if (status.ok()) {
    events.BindText(1, task_id);
    if (events.Step() != SQLITE_DONE) status = events.Error("delete events");
  }
  if (status.ok()) {
    task.BindText(1, task_id);
    if (task.Step() != SQLITE_DONE) status = task.Error("delete task");
  }
  if (!status.ok()) {
    Exec("ROLLBACK;").IgnoreError();
    return status;
  }
  return Exec("COMMIT;");
}

absl::Status TaskStore::DeleteTask(const std::string& task_id) {
  absl::MutexLock lock(&mutex_);
  ASSIGN_OR_RETURN(const v1::Task task, GetTaskLocked(task_id));
  if (task.status() == v1::TASK_STATUS_QUEUED || task.status() == v1::TASK_STATUS_RUNNING) {
    return absl::FailedPreconditionError(absl::StrCat("task ", task_id, " is ",
                                                      v1::TaskStatus_Name(task.status()),
                                                      ": cancel it (CancelTask) before deleting it"));
  }
  return DeleteTaskLocked(task_id);
}

absl::StatusOr<int64_t> TaskStore::ApplyRetention(absl::Time now) {
  absl::MutexLock lock(&mutex_);
  return ApplyRetentionLocked(now);
}

absl::StatusOr<int64_t> TaskStore::ApplyRetentionLocked(absl::Time now) {
  const RetentionPolicy& policy = options_.retention;
  // Finished tasks, oldest first, that a rule selects: older than max_age, or beyond the newest max_tasks.
  std::vector<std::string> doomed;
  auto collect = [&doomed](Statement& select) -> absl::Status {
    RETURN_IF_ERROR(select.ok());
    int rc;
    while ((rc = select.Step()) == SQLITE_ROW) doomed.push_back(select.ColumnText(0));
    return rc == SQLITE_DONE ? absl::OkStatus() : select.Error("retention");
  };
  constexpr char kFinished[] = "status NOT IN (1, 2)";  // TASK_STATUS_QUEUED, TASK_STATUS_RUNNING
  static_assert(v1::TASK_STATUS_QUEUED == 1 && v1::TASK_STATUS_RUNNING == 2);
  if (policy.max_age != absl::InfiniteDuration()) {
    Statement old(db_, absl::StrCat("SELECT task_id FROM tasks WHERE ", kFinished,
                                    " AND create_time_us < ?1 ORDER BY create_time_us ASC;").c_str());
    old.BindInt(1, Micros(now - policy.max_age));
    RETURN_IF_ERROR(collect(old));
  }
  if (policy.max_tasks > 0) {
    Statement surplus(db_, absl::StrCat("SELECT task_id FROM tasks WHERE ", kFinished,
                                        " ORDER BY create_time_us DESC, task_id DESC LIMIT -1 OFFSET ?1;")
                               .c_str());
    surplus.BindInt(1, policy.max_tasks);
    RETURN_IF_ERROR(collect(surplus));
  }
  int64_t deleted = 0;
  std::set<std::string> gone;
  for (const std::string& id : doomed) {
    if (!gone.insert(id).second) continue;
    RETURN_IF_ERROR(DeleteTaskLocked(id));
    ++deleted;
  }
  if (policy.max_bytes > 0) {
    // Oldest finished first, in batches, until the database is under the bound (or nothing finished is left).
    for (int batch = 0; batch < 1000; ++batch) {
      ASSIGN_OR_RETURN(const int64_t used, DatabaseBytesLocked());
      if (used <= policy.max_bytes) break;
      Statement oldest(db_, absl::StrCat("SELECT task_id FROM tasks WHERE ", kFinished,
                                         " ORDER BY create_time_us ASC, task_id ASC LIMIT 16;")
                                .c_str());
      std::vector<std::string> ids;
      RETURN_IF_ERROR(oldest.ok());
      while (oldest.Step() == SQLITE_ROW) ids.push_back(oldest.ColumnText(0));
      if (ids.empty()) break;
      for (const std::string& id : ids) {
        RETURN_IF_ERROR(DeleteTaskLocked(id));
        ++deleted;
        ASSIGN_OR_RETURN(const int64_t now_used, DatabaseBytesLocked());
        if (now_used <= policy.max_bytes) break;
      }
    }
  }
  return deleted;
}

absl::StatusOr<std::vector<std::string>> TaskStore::InterruptUnfinished(absl::Time now,
                                                                        const std::string& reason) {
  std::vector<v1::Task> unfinished;
  {
    absl::MutexLock lock(&mutex_);
    Statement select(db_, "SELECT record FROM tasks WHERE status IN (?1, ?2);");
    RETURN_IF_ERROR(select.ok());
    select.BindInt(1, v1::TASK_STATUS_QUEUED);
    select.BindInt(2, v1::TASK_STATUS_RUNNING);
    while (select.Step() == SQLITE_ROW) {
      ASSIGN_OR_RETURN(v1::Task task, ParseTask(select.ColumnBlob(0)));
      unfinished.push_back(std::move(task));
    }
  }
  std::vector<std::string> ids;
  const google::protobuf::Timestamp time = TimeUtil::MicrosecondsToTimestamp(Micros(now));
  for (v1::Task& task : unfinished) {
    task.set_status(v1::TASK_STATUS_INTERRUPTED);
    task.set_status_message(reason);
    RETURN_IF_ERROR(UpdateTask(task, now));
    // The log ends as every task's does, so a WatchTask on it finishes cleanly; a task interrupted while it
    // waited in the queue had no event yet and gets its TaskAccepted first.
    uint64_t sequence = task.last_sequence();
    if (sequence == 0) {
      v1::TaskEvent accepted;
      accepted.set_task_id(task.task_id());
      accepted.set_sequence(++sequence);
      *accepted.mutable_time() = time;
      *accepted.mutable_accepted()->mutable_request() = task.request();
      accepted.mutable_accepted()->set_world_id(task.world_id());
      accepted.mutable_accepted()->set_instruction(task.instruction());
      RETURN_IF_ERROR(AppendEvent(accepted));
    }
    v1::TaskEvent finished;
    finished.set_task_id(task.task_id());
    finished.set_sequence(sequence + 1);
    *finished.mutable_time() = time;
    finished.mutable_finished()->set_status(v1::TASK_STATUS_INTERRUPTED);
    finished.mutable_finished()->set_status_message(reason);
    *finished.mutable_finished()->mutable_metrics() = task.metrics();
    RETURN_IF_ERROR(AppendEvent(finished));
    ids.push_back(task.task_id());
  }
  return ids;
}

}  // namespace exs2d::orchestrator
