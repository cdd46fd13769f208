// Checks a received request against a LimitTable before any work is done on it, by walking the message's
// protobuf descriptor -- one mechanism for every service instead of checks scattered in handlers. gRPC servers
// apply it to every request through ValidatingService (common/server), which ServerRunner installs.
//
// What is checked, in this order, level by level from the request down:
//   1. counts and lengths: every repeated field's entry count and every string/bytes length against its bound
//      (a 40 000-object scene is refused after one size comparison, before any object is looked at);
//   2. unknown fields: more than DefaultLimits::max_unknown_field_bytes in one message is refused; fewer are
//      stripped by Validate, so nothing unknown is ever passed on or stored;
//   3. every element: float/double finite (unless the entry allows otherwise) and within its range, enum values
//      known to the schema (proto3 keeps unknown numbers), string/bytes elements of repeated fields in bound;
//   4. nested messages, recursively, up to DefaultLimits::max_depth.
//
// Errors are INVALID_ARGUMENT naming the field path from the request, e.g.
//   "scene.objects: 40000 entries, at most 128 allowed"
//   "scene.objects[3].size_m.x: not finite (nan)"
//   "actions[0].object_height_m: -1 is outside [0, 2]"
//   "sim_episode.family: 6291456 bytes, at most 64 allowed"
//   "(request): 6291461 bytes of unknown fields (field numbers 99), at most 1024 allowed"
//
// Cost: linear in the number of fields set; nothing is copied. Thread-safety: const methods are thread-safe.
#ifndef EXS2D_COMMON_VALIDATION_REQUEST_VALIDATOR_H_
#define EXS2D_COMMON_VALIDATION_REQUEST_VALIDATOR_H_

#include <google/protobuf/message.h>

#include <memory>

#include "absl/status/status.h"
#include "common/validation/limit_table.h"

namespace exs2d::validation {

class RequestValidator final {
 public:
  explicit RequestValidator(std::shared_ptr<const LimitTable> limits);

  // Checks `message`; on success strips its (small) unknown fields. On failure `message` is left as it was.
  absl::Status Validate(google::protobuf::Message& message) const;
  // Checks only, changing nothing (unknown fields within bound are accepted).
  absl::Status Check(const google::protobuf::Message& message) const;

  const LimitTable& limits() const { return *limits_; }

 private:
  std::shared_ptr<const LimitTable> limits_;
};

}  // namespace exs2d::validation

#endif  // EXS2D_COMMON_VALIDATION_REQUEST_VALIDATOR_H_
