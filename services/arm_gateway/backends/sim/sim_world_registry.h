// Several independent simulated cells in one process (docs/architecture.md §7: one world per task, for evaluation at
// scale), created and deleted by id.
//
// Thread-safety: all methods are thread-safe. Worlds are handed out as shared_ptr: a world deleted while
// another thread is still using it stays alive until that thread drops its reference. Each world has its own
// mjModel/mjData/OSMesa context, so different worlds step and render in parallel on different threads.
// Errors: CreateWorld: the world's Create errors; ALREADY_EXISTS for a taken id; RESOURCE_EXHAUSTED when
// max_worlds worlds exist. GetWorld / DeleteWorld: NOT_FOUND for an unknown id.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_WORLD_REGISTRY_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_WORLD_REGISTRY_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "services/arm_gateway/backends/sim/sim_types.h"
#include "services/arm_gateway/backends/sim/sim_world.h"

namespace exs2d::arm_gateway::sim {

class SimWorldRegistry final {
 public:
  explicit SimWorldRegistry(int max_worlds = 64) : max_worlds_(max_worlds) {}

  // Builds a world; `id` empty picks a fresh one ("world-1", "world-2", ...). Returns the id.
  absl::StatusOr<std::string> CreateWorld(const SimWorldConfig& config, absl::string_view id = "");
  absl::StatusOr<std::shared_ptr<SimWorld>> GetWorld(absl::string_view id) const;
  absl::Status DeleteWorld(absl::string_view id);
  std::vector<std::string> WorldIds() const;
  int size() const;

 private:
  const int max_worlds_;
  mutable absl::Mutex mu_;
  std::map<std::string, std::shared_ptr<SimWorld>, std::less<>> worlds_ ABSL_GUARDED_BY(mu_);
  std::uint64_t next_id_ ABSL_GUARDED_BY(mu_) = 1;
};

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_WORLD_REGISTRY_H_
