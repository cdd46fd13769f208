// Per-thread logging context: key=value pairs (a task id, a request id, an arm name...) that every log line
// written on this thread carries while a ScopedLogContext is alive. The service's logger (see logging.h) puts
// them after the level, e.g.
//
//   [2025-01-01 12:00:00.000] [orchestrator] [info] [task_id=t-42 round=3] planned 2 actions
//
//   void Handle(const Request& request) {
//     ScopedLogContext task_scope("task_id", request.task_id());
//     spdlog::info("planned {} actions", n);   // line carries task_id=...
//   }
//
// Scopes nest (inner pairs are appended; a key set again is shown twice, innermost last) and must be
// destroyed in reverse order of creation on the thread that made them, which a stack object guarantees.
// Work handed to another thread does not inherit the context: open a scope there too (CurrentLogContext()
// can be captured and re-applied with ScopedLogContext::FromSnapshot).
//
// Thread-safety: each thread has its own context; nothing is shared.
#ifndef EXS2D_COMMON_LOGGING_LOG_CONTEXT_H_
#define EXS2D_COMMON_LOGGING_LOG_CONTEXT_H_

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/string_view.h"

namespace exs2d {

class ScopedLogContext {
 public:
  using Pairs = std::vector<std::pair<std::string, std::string>>;

  ScopedLogContext(absl::string_view key, absl::string_view value);
  // Re-applies pairs captured with CurrentLogContextPairs() on another thread.
  explicit ScopedLogContext(const Pairs& pairs);
  ~ScopedLogContext();

  ScopedLogContext(const ScopedLogContext&) = delete;
  ScopedLogContext& operator=(const ScopedLogContext&) = delete;

 private:
  std::size_t previous_size_;
};

// The pairs active on this thread, outermost first.
const ScopedLogContext::Pairs& CurrentLogContextPairs();

// "key=value key2=value2", empty when no scope is active on this thread.
std::string CurrentLogContext();

}  // namespace exs2d

#endif  // EXS2D_COMMON_LOGGING_LOG_CONTEXT_H_
