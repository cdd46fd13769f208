// The project's request bounds: the one table that every ExS2D server's requests are checked against (by
// RequestValidator, installed by ServerRunner). docs/reliability.md lists the same table; its test checks that
// every key names a field of the protos in proto/exs2d.
//
// Counts follow what the services can do: the coordinator schedules at most 64 subtasks
// (services/coordinator/scheduling/schedule.h kMaxSchedulingTasks), a cell has at most 8 arms
// (common/robot/cell_collision_checker.cc), arms have at most 16 joints. Lengths in bytes, ranges in the
// field's unit (meters, seconds, radians). Fields not listed get kExs2dDefaultLimits.
//
// Thread-safety: the functions are thread-safe; the table they return is immutable.
#ifndef EXS2D_COMMON_VALIDATION_EXS2D_REQUEST_LIMITS_H_
#define EXS2D_COMMON_VALIDATION_EXS2D_REQUEST_LIMITS_H_

#include <memory>

#include "absl/status/statusor.h"
#include "common/validation/limit_table.h"
#include "common/validation/request_validator.h"

namespace exs2d::validation {

// Defaults for any field not in the table.
DefaultLimits Exs2dDefaultLimits();

// The table's entries (key, limit), in proto order.
LimitTable::Entries Exs2dLimitEntries();

// The table resolved against the generated pool; keys of protos not linked into the binary are skipped
// unless `require_all_keys`. INVALID_ARGUMENT only for a broken table (the unit test keeps it whole).
absl::StatusOr<std::shared_ptr<const LimitTable>> Exs2dRequestLimits(bool require_all_keys = false);

// A validator over Exs2dRequestLimits(), built once per process (first call).
std::shared_ptr<const RequestValidator> Exs2dRequestValidator();

}  // namespace exs2d::validation

#endif  // EXS2D_COMMON_VALIDATION_EXS2D_REQUEST_LIMITS_H_
