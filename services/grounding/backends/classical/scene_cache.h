// A small bounded cache of parsed scenes, keyed by the content of the observation and the workspace it was
// projected onto. The orchestrator sends the same observation to DescribeScene and then to GroundSubtask once
// per ready subtask (docs/architecture.md §2 diagram); with the cache only the first call pays for the heightmap, colour
// classes and template matching. Entries are immutable (shared_ptr<const ParsedScene>): callers must never
// write into their cv::Mat buffers (clone what you hand out).
//
// Key: a 64-bit hash of the colour and depth pixels plus the exact intrinsics, camera pose, depth range and
// workspace. A hash collision (two different images with equal hashes and equal geometry) would return the
// wrong scene; at 2^-64 per lookup over a handful of entries this is accepted.
//
// Replicas do not share caches: behind a round-robin channel a GroundSubtask may land on a replica that has
// not seen the observation and simply parses it.
//
// Coalescing: GetOrParse runs the parse outside the mutex, once per key at a time. A caller that misses on a
// key another thread is already parsing waits for that parse and shares its result (or its error) instead of
// parsing the same frame again; calls on other keys are not held up.
//
// Thread-safety: all methods are thread-safe (one mutex; parses run outside it).
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SCENE_CACHE_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SCENE_CACHE_H_

#include <array>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "services/grounding/backends/classical/scene_parser.h"
#include "services/grounding/perception/observation.h"

namespace exs2d::grounding {

struct SceneKey {
  uint64_t pixels_hash = 0;
  int width = 0;
  int height = 0;
  // Intrinsics (4), camera pose matrix (16), depth range (2), workspace bounds (6), pixel size (1).
  std::array<double, 29> geometry{};

  bool operator==(const SceneKey& other) const {
    return pixels_hash == other.pixels_hash && width == other.width && height == other.height &&
           geometry == other.geometry;
  }
};

SceneKey MakeSceneKey(const Observation& observation, const WorkspaceBounds& workspace, double pixel_size_m);

class SceneCache {
 public:
  // capacity 0 disables the cache (Find always misses, Insert drops).
  explicit SceneCache(int capacity) : capacity_(capacity) {}

  using Parse = std::function<absl::StatusOr<ParsedScene>()>;

  // The cached scene of `key`; otherwise the result of `parse` (cached when it succeeded). While one call
  // parses a key, other calls on that key wait for it and return its result: `parse` runs once per key at a
  // time. A failed parse is not cached (each waiter gets its status; a later call parses again). With
  // capacity 0 every call parses (no waiting, no caching).
  absl::StatusOr<std::shared_ptr<const ParsedScene>> GetOrParse(const SceneKey& key, const Parse& parse);

  std::shared_ptr<const ParsedScene> Find(const SceneKey& key);
  void Insert(const SceneKey& key, std::shared_ptr<const ParsedScene> scene);

  int64_t hits() const;
  int64_t misses() const;
  // Calls that found their key being parsed by another call and waited for it (counted as they start to
  // wait; they are neither hits nor misses).
  int64_t coalesced() const;

 private:
  struct Entry {
    SceneKey key;
    std::shared_ptr<const ParsedScene> scene;
  };
  // A parse in progress; waiters hold it by shared_ptr until they have read the result.
  struct InFlight {
    SceneKey key;
    bool done = false;
    absl::StatusOr<std::shared_ptr<const ParsedScene>> result;
  };

  std::shared_ptr<const ParsedScene> FindLocked(const SceneKey& key) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  void InsertLocked(const SceneKey& key, std::shared_ptr<const ParsedScene> scene)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const int capacity_;
  mutable absl::Mutex mutex_;
  std::list<Entry> entries_ ABSL_GUARDED_BY(mutex_);  // Most recently used first.
  std::list<std::shared_ptr<InFlight>> in_flight_ ABSL_GUARDED_BY(mutex_);
  int64_t hits_ ABSL_GUARDED_BY(mutex_) = 0;
  int64_t misses_ ABSL_GUARDED_BY(mutex_) = 0;
  int64_t coalesced_ ABSL_GUARDED_BY(mutex_) = 0;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SCENE_CACHE_H_
