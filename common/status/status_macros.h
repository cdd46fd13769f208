// Early-return helpers for absl::Status / absl::StatusOr. Debian's Abseil 20220623 ships neither
// RETURN_IF_ERROR nor ASSIGN_OR_RETURN, so the project keeps this small local pair.
//
//   RETURN_IF_ERROR(DoThing());
//   ASSIGN_OR_RETURN(auto value, ComputeValue());       // value is T, moved out of StatusOr<T>
//   ASSIGN_OR_RETURN(existing_variable, ComputeValue());
#ifndef EXS2D_COMMON_STATUS_STATUS_MACROS_H_
#define EXS2D_COMMON_STATUS_STATUS_MACROS_H_

#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define EXS2D_STATUS_CONCAT_INNER_(a, b) a##b
#define EXS2D_STATUS_CONCAT_(a, b) EXS2D_STATUS_CONCAT_INNER_(a, b)

#define RETURN_IF_ERROR(expr)                               \
  do {                                                      \
    ::absl::Status exs2d_status_ = (expr);                  \
    if (!exs2d_status_.ok()) return exs2d_status_;          \
  } while (false)

#define EXS2D_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expr)   \
  auto statusor = (expr);                                   \
  if (!statusor.ok()) return std::move(statusor).status();  \
  lhs = std::move(statusor).value()

#define ASSIGN_OR_RETURN(lhs, expr) \
  EXS2D_ASSIGN_OR_RETURN_IMPL_(EXS2D_STATUS_CONCAT_(exs2d_statusor_, __LINE__), lhs, expr)

#endif  // EXS2D_COMMON_STATUS_STATUS_MACROS_H_
