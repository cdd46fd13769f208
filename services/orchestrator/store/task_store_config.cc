#include "services/orchestrator/store/task_store_config.h"

#include <cstdint>
#include <limits>

#include "common/status/status_macros.h"

namespace exs2d::orchestrator {

absl::StatusOr<TaskStoreOptions> ReadTaskStoreOptions(ConfigReader& reader) {
  constexpr int64_t kMaxBytes = std::numeric_limits<int64_t>::max() / 2;
  TaskStoreOptions options;
  ASSIGN_OR_RETURN(options.max_database_bytes,
                   reader.GetInt("store.max_database_bytes", 0, kMaxBytes, int64_t{1} << 30));
  ASSIGN_OR_RETURN(options.max_page_bytes,
                   reader.GetInt("store.max_page_bytes", 4096, int64_t{1} << 30, int64_t{2} << 20));
  ASSIGN_OR_RETURN(const double max_age_s,
                   reader.GetDouble("store.retention.max_age_s", 0, 100.0 * 365 * 86400, 30.0 * 86400));
  options.retention.max_age = max_age_s > 0 ? absl::Seconds(max_age_s) : absl::InfiniteDuration();
  ASSIGN_OR_RETURN(options.retention.max_tasks, reader.GetInt("store.retention.max_tasks", 0, kMaxBytes, 10000));
  ASSIGN_OR_RETURN(options.retention.max_bytes,
                   reader.GetInt("store.retention.max_bytes", 0, kMaxBytes, int64_t{512} << 20));
  return options;
}

}  // namespace exs2d::orchestrator
