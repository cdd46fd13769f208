// The orchestrator config's `store:` section beyond `store.path`: the retention policy, the database size cap
// and the ListTasks page byte budget (TaskStoreOptions). Keys, with their defaults:
//
//   store:
//     max_database_bytes: 1073741824   # 1 GiB; new tasks RESOURCE_EXHAUSTED above it (0 = no cap)
//     max_page_bytes: 2097152          # 2 MiB of tasks per ListTasks page (clients' default limit is 4 MiB)
//     retention:
//       max_age_s: 2592000             # finished tasks older than 30 days are deleted (0 = keep)
//       max_tasks: 10000               # finished tasks kept, newest first (0 = no limit)
//       max_bytes: 536870912           # 512 MiB: oldest finished tasks deleted above it (0 = no limit)
//
// Errors are the ConfigReader's: INVALID_ARGUMENT naming the key and its source.
//
// Thread-safety: a function of its arguments.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_STORE_TASK_STORE_CONFIG_H_
#define EXS2D_SERVICES_ORCHESTRATOR_STORE_TASK_STORE_CONFIG_H_

#include "absl/status/statusor.h"
#include "common/config/config_reader.h"
#include "services/orchestrator/store/task_store.h"

namespace exs2d::orchestrator {

absl::StatusOr<TaskStoreOptions> ReadTaskStoreOptions(ConfigReader& reader);

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_STORE_TASK_STORE_CONFIG_H_
