// Decoded observations the replica has just been sent, by id, so that the GroundSubtask calls following a
// DescribeScene can name the observation (GroundSubtaskRequest.observation_id) instead of carrying the 2 MB
// RGB-D frame again: the orchestrator's closed loop sends one frame per round to DescribeScene and then one
// GroundSubtask per ready subtask on that same frame. Serialising, copying and decoding the frame per call
// cost far more than grounding on the parsed scene (services/grounding/README.md, "Observation ids").
//
// Ids are given by the caller (grounding_conversions ObservationIdOf: a hash of the observation's content),
// so replicas name one observation alike; a replica that never saw an observation, or has evicted it, simply
// does not find it. Entries are immutable (shared_ptr<const Observation>); their cv::Mat buffers are never
// written. A bounded LRU: Put and a successful Find make an entry the most recent; beyond `capacity` the
// least recent is dropped. Capacity 0 disables the store (Put drops, Find misses).
//
// Thread-safety: all methods are thread-safe (one mutex, held only for list updates).
#ifndef EXS2D_SERVICES_GROUNDING_OBSERVATION_STORE_H_
#define EXS2D_SERVICES_GROUNDING_OBSERVATION_STORE_H_

#include <cstdint>
#include <list>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "services/grounding/perception/observation.h"

namespace exs2d::grounding {

class ObservationStore final {
 public:
  explicit ObservationStore(int capacity) : capacity_(capacity) {}

  bool enabled() const { return capacity_ > 0; }

  // Keeps `observation` under `id` (replacing an entry with the same id).
  void Put(const std::string& id, std::shared_ptr<const Observation> observation);
  // The observation kept under `id`, or nullptr.
  std::shared_ptr<const Observation> Find(const std::string& id);

  int64_t hits() const;
  int64_t misses() const;

 private:
  struct Entry {
    std::string id;
    std::shared_ptr<const Observation> observation;
  };

  const int capacity_;
  mutable absl::Mutex mutex_;
  std::list<Entry> entries_ ABSL_GUARDED_BY(mutex_);  // Most recently used first.
  int64_t hits_ ABSL_GUARDED_BY(mutex_) = 0;
  int64_t misses_ ABSL_GUARDED_BY(mutex_) = 0;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_OBSERVATION_STORE_H_
