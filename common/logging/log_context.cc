#include "common/logging/log_context.h"

#include "absl/strings/str_cat.h"

namespace exs2d {
namespace {

ScopedLogContext::Pairs& ThreadPairs() {
  thread_local ScopedLogContext::Pairs pairs;
  return pairs;
}

}  // namespace

ScopedLogContext::ScopedLogContext(absl::string_view key, absl::string_view value)
    : previous_size_(ThreadPairs().size()) {
  ThreadPairs().emplace_back(std::string(key), std::string(value));
}

ScopedLogContext::ScopedLogContext(const Pairs& pairs) : previous_size_(ThreadPairs().size()) {
  // Copy first: `pairs` may be this thread's own vector, which the insertion would invalidate.
  const Pairs copy = pairs;
  ThreadPairs().insert(ThreadPairs().end(), copy.begin(), copy.end());
}

ScopedLogContext::~ScopedLogContext() { ThreadPairs().resize(previous_size_); }

const ScopedLogContext::Pairs& CurrentLogContextPairs() { return ThreadPairs(); }

std::string CurrentLogContext() {
  std::string out;
  for (const auto& [key, value] : ThreadPairs()) {
    if (!out.empty()) out.push_back(' ');
    absl::StrAppend(&out, key, "=", value);
  }
  return out;
}

}  // namespace exs2d
