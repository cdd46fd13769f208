// A closed-loop GroundSubtask load: on each target (a channel to one grounding replica, or one round-robin
// channel over all of them) it keeps `in_flight_per_target` calls in flight, starting the next call the
// moment one returns, until `max_calls` calls have been started in all or `max_duration` has passed; then it
// waits for the calls in flight. Calls go through gRPC's callback API, so the load generator needs no thread
// per call and spends a few tens of microseconds of CPU per call (Result::client_cpu_s says how much).
//
// The request is sent as given: the scale-out bench gives one that names its observation by
// `observation_id` (a few hundred bytes), registered on every replica by a DescribeScene first.
//
// Units: seconds and milliseconds as named. Thread-safety: Run may be called from one thread at a time; it
// blocks until every call it started has returned. Errors: INVALID_ARGUMENT for a bad option or no target
// (the option named); failed calls are counted per status code in the result, not returned as an error.
#ifndef EXS2D_TOOLS_SCALEOUT_CLOSED_LOOP_LOAD_H_
#define EXS2D_TOOLS_SCALEOUT_CLOSED_LOOP_LOAD_H_

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "exs2d/grounding/v1/grounding.grpc.pb.h"

namespace exs2d::scaleout {

struct LoadTarget {
  std::string name;  // For the result: the replica's address, or "round_robin".
  std::shared_ptr<grpc::Channel> channel;
};

struct LoadOptions {
  int in_flight_per_target = 4;
  int64_t max_calls = 1000;  // In all targets together.
  absl::Duration max_duration = absl::Seconds(20);
  absl::Duration call_timeout = absl::Seconds(10);
};

struct TargetCounts {
  std::string name;
  int64_t ok = 0;
  int64_t failed = 0;
};

struct LoadResult {
  int64_t ok = 0;
  int64_t failed = 0;
  double wall_s = 0.0;                    // First call started → last call returned.
  double client_cpu_s = 0.0;              // This process's user + system CPU over the run.
  std::vector<double> latency_ms;         // Of the successful calls, ascending.
  std::vector<TargetCounts> per_target;   // In target order.
  std::map<std::string, int64_t> errors;  // "CODE: message" → count (first 10 distinct).
};

class ClosedLoopLoad final {
 public:
  static absl::StatusOr<LoadResult> Run(const LoadOptions& options, const std::vector<LoadTarget>& targets,
                                        const grounding::v1::GroundSubtaskRequest& request);
};

// The value at quantile q in [0, 1] of ascending `sorted` (linear interpolation); 0 when empty.
double Quantile(const std::vector<double>& sorted, double q);

}  // namespace exs2d::scaleout

#endif  // EXS2D_TOOLS_SCALEOUT_CLOSED_LOOP_LOAD_H_
