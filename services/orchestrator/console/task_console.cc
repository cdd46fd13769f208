#include "services/orchestrator/console/task_console.h"

#include <google/protobuf/util/json_util.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "services/orchestrator/recording/task_recorder.h"

namespace exs2d::orchestrator::console {
namespace {

using Query = std::map<std::string, std::string>;

metrics::HttpReply Error(int status, const std::string& message) {
  metrics::HttpReply reply;
  reply.status = status;
  reply.content_type = "application/json";
  reply.body = absl::StrCat("{\"error\":\"", message, "\"}");
  for (char& c : reply.body) {
    if (c == '\n') c = ' ';
  }
  return reply;
}

metrics::HttpReply FromStatus(const absl::Status& status) {
  const int code = absl::IsNotFound(status) ? 404 : absl::IsInvalidArgument(status) ? 400 : 503;
  std::string message(status.message());
  for (char& c : message) {
    if (c == '"' || c == '\\') c = '\'';
  }
  return Error(code, message);
}

std::string Json(const google::protobuf::Message& message) {
  std::string out;
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  if (!google::protobuf::util::MessageToJsonString(message, &out, options).ok()) return "null";
  return out;
}

metrics::HttpReply JsonReply(std::string body) {
  metrics::HttpReply reply;
  reply.content_type = "application/json";
  reply.body = std::move(body);
  return reply;
}

absl::StatusOr<std::string> Param(const Query& query, const std::string& name) {
  auto it = query.find(name);
  if (it == query.end() || it->second.empty()) return absl::InvalidArgumentError(absl::StrCat(name, ": required"));
  return it->second;
}

metrics::HttpReply Tasks(TaskStore* store, const Query& query) {
  v1::TaskStatus status = v1::TASK_STATUS_UNSPECIFIED;
  if (auto it = query.find("status"); it != query.end() && !it->second.empty()) {
    if (!v1::TaskStatus_Parse(absl::StrCat("TASK_STATUS_", it->second), &status)) {
      return Error(400, absl::StrCat("status: unknown task status '", it->second, "'"));
    }
  }
  uint32_t limit = 50;
  if (auto it = query.find("limit"); it != query.end()) {
    if (!absl::SimpleAtoi(it->second, &limit) || limit < 1 || limit > 200) {
      return Error(400, "limit: expected an integer in [1, 200]");
    }
  }
  absl::StatusOr<TaskPage> page = store->ListTasks(limit, "", status);
  if (!page.ok()) return FromStatus(page.status());
  std::string body = "{\"tasks\":[";
  for (std::size_t i = 0; i < page->tasks.size(); ++i) absl::StrAppend(&body, i ? "," : "", Json(page->tasks[i]));
  absl::StrAppend(&body, "]}");
  return JsonReply(std::move(body));
}

metrics::HttpReply TaskDetail(TaskStore* store, const Query& query) {
  absl::StatusOr<std::string> id = Param(query, "task_id");
  if (!id.ok()) return FromStatus(id.status());
  absl::StatusOr<v1::Task> task = store->GetTask(*id);
  if (!task.ok()) return FromStatus(task.status());
  absl::StatusOr<std::vector<v1::TaskEvent>> events = store->ListEvents(*id, 0);
  if (!events.ok()) return FromStatus(events.status());
  std::string body = absl::StrCat("{\"task\":", Json(*task), ",\"events\":[");
  for (std::size_t i = 0; i < events->size(); ++i) {
    v1::TaskEvent event = (*events)[i];
    if (event.has_observation_captured()) event.mutable_observation_captured()->clear_thumbnail();
    absl::StrAppend(&body, i ? "," : "", Json(event));
  }
  absl::StrAppend(&body, "]}");
  return JsonReply(std::move(body));
}

metrics::HttpReply Thumbnail(TaskStore* store, const Query& query) {
  absl::StatusOr<std::string> id = Param(query, "task_id");
  if (!id.ok()) return FromStatus(id.status());
  uint32_t round = 0;
  if (auto it = query.find("round"); it != query.end() && !absl::SimpleAtoi(it->second, &round)) {
    return Error(400, "round: expected a non-negative integer");
  }
  absl::StatusOr<std::vector<v1::TaskEvent>> events = store->ListEvents(*id, 0);
  if (!events.ok()) return FromStatus(events.status());
  const v1::ObservationCaptured* found = nullptr;
  for (const v1::TaskEvent& event : *events) {
    if (!event.has_observation_captured() || event.observation_captured().thumbnail().data().empty()) continue;
    if (query.count("round") == 0 || event.observation_captured().round() == round) found = &event.observation_captured();
  }
  if (found == nullptr) return Error(404, absl::StrCat("task_id: no camera frame of task ", *id, " yet"));
  metrics::HttpReply reply;
  reply.content_type = "image/jpeg";
  reply.body = found->thumbnail().data();
  return reply;
}

metrics::HttpReply Recording(const Query& query) {
  absl::StatusOr<std::string> id = Param(query, "task_id");
  if (!id.ok()) return FromStatus(id.status());
  std::shared_ptr<recording::TaskRecorder> recorder = recording::InstalledTaskRecorder();
  if (recorder == nullptr) return Error(404, "recording is off (recording.enabled)");
  absl::StatusOr<std::string> path = recorder->RecordingPath(*id);
  if (!path.ok()) return FromStatus(path.status());
  std::ifstream file(*path, std::ios::binary);
  std::stringstream contents;
  contents << file.rdbuf();
  metrics::HttpReply reply;
  reply.content_type = "application/octet-stream";
  reply.body = contents.str();
  return reply;
}

}  // namespace

std::map<std::string, metrics::HttpHandler> ConsoleRoutes(TaskStore* store) {
  std::map<std::string, metrics::HttpHandler> routes;
  routes["/"] = [](const Query&) {
    metrics::HttpReply reply;
    reply.content_type = "text/html; charset=utf-8";
    reply.body = ConsolePage();
    return reply;
  };
  routes["/api/tasks"] = [store](const Query& query) { return Tasks(store, query); };
  routes["/api/task"] = [store](const Query& query) { return TaskDetail(store, query); };
  routes["/api/thumbnail"] = [store](const Query& query) { return Thumbnail(store, query); };
  routes["/recording"] = [](const Query& query) { return Recording(query); };
  return routes;
}

}  // namespace exs2d::orchestrator::console
