// Incremental reader for one Pro 630 reply `name:value` on a byte stream that has no delimiter.
//
// The controller sends no terminator, may split a reply across TCP segments, and a connection can carry stale
// or garbled bytes (a late reply to an earlier, timed-out request; a greeting). The reader therefore:
//   1. resyncs on the expected `name:` and discards everything before it;
//   2. for a value starting with '[' waits for the closing ']' (list replies and `[ok]`);
//   3. for a kFlag reply (state_check, check_running, wait_command_done) a single digit completes it;
//   4. anything else (an error text such as `name:error ...`) has no end marker: the reader reports
//      kNeedsQuiet and the caller declares it complete when no further byte arrives within a quiet period.
//
// Thread-safety: none (one reader per request, owned by the connection that holds the request lock).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_PRO630_REPLY_READER_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_PRO630_REPLY_READER_H_

#include <cstddef>
#include <string>

#include "absl/strings/string_view.h"

namespace exs2d::arm_gateway::elephant {

// What the value of a successful reply looks like.
enum class ReplyShape {
  kBracketed,  // `[ok]` or `[a, b, ...]`.
  kFlag,       // One digit: `0` / `1`.
};

class Pro630ReplyReader final {
 public:
  enum class State {
    kIncomplete,  // Keep reading.
    kComplete,    // value() is the whole reply value.
    kNeedsQuiet,  // value() so far is free text; complete once the stream goes quiet.
  };

  Pro630ReplyReader(absl::string_view command_name, ReplyShape shape);

  // Feeds received bytes; returns the new state.
  State Append(absl::string_view bytes);

  State state() const { return state_; }
  // True once `name:` has been seen.
  bool synced() const { return synced_; }
  // The text after `name:` (the whole value once complete).
  const std::string& value() const { return value_; }
  // Bytes thrown away while resyncing or after the reply ended (stale or garbled input).
  size_t discarded_bytes() const { return discarded_bytes_; }

 private:
  void Evaluate();

  std::string marker_;  // "name:"
  ReplyShape shape_;
  std::string pending_;  // Bytes not yet matched against the marker.
  std::string value_;
  bool synced_ = false;
  State state_ = State::kIncomplete;
  size_t discarded_bytes_ = 0;
};

}  // namespace exs2d::arm_gateway::elephant

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_PRO630_REPLY_READER_H_
