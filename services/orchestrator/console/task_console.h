// The orchestrator's live web console, served on its metrics HTTP port (ServiceMain::AddHttpRoute):
//
//   GET /                 the page (HTML + JS, no external assets): the task list with a status filter and a
//                         text filter, and one task live -- camera thumbnail of the last round, the subtask DAG
//                         by precedence level, the two-arm timeline round by round, stage timings, reward --
//                         with links to the task's recording and to /metrics. It polls the JSON below.
//   GET /api/tasks        {"tasks": [Task...]} newest first; ?status=SUCCEEDED (TaskStatus without prefix),
//                         ?limit=N (1..200, default 50)
//   GET /api/task         ?task_id=  {"task": Task, "events": [TaskEvent...]} (thumbnails left out)
//   GET /api/thumbnail    ?task_id=[&round=]  image/jpeg, the last (or that round's) ObservationCaptured thumbnail
//   GET /recording        ?task_id=  the task's MCAP file (application/octet-stream) when it was recorded
//
// Messages are proto3 JSON (lowerCamelCase). The console only reads: it changes nothing, so it needs no
// authentication; task control stays on the gRPC API with its bearer token. Bad query parameters are 400 with
// the parameter named; an unknown task 404.
//
// Thread-safety: handlers run on the HTTP server's worker threads; the store is thread-safe.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_CONSOLE_TASK_CONSOLE_H_
#define EXS2D_SERVICES_ORCHESTRATOR_CONSOLE_TASK_CONSOLE_H_

#include <map>
#include <string>

#include "common/metrics/metrics_http_server.h"
#include "services/orchestrator/store/task_store.h"

namespace exs2d::orchestrator::console {

// The routes above; `store` must outlive the HTTP server they are installed on.
std::map<std::string, metrics::HttpHandler> ConsoleRoutes(TaskStore* store);

// The page itself (for tests).
const char* ConsolePage();

}  // namespace exs2d::orchestrator::console

#endif  // EXS2D_SERVICES_ORCHESTRATOR_CONSOLE_TASK_CONSOLE_H_
