#include "services/arm_gateway/backends/sim/sim_renderer_pool.h"

#include <utility>

namespace exs2d::arm_gateway::sim {

SimRendererPool& SimRendererPool::Global() {
  // As many as worlds usually run at once (benchmark concurrency, a cell or two); never destroyed, so no
  // OSMesa teardown races process exit.
  static SimRendererPool* const pool = new SimRendererPool(4);
  return *pool;
}

std::unique_ptr<SimRenderer> SimRendererPool::Take(int width_px, int height_px) {
  absl::MutexLock lock(&mutex_);
  for (auto it = free_.begin(); it != free_.end(); ++it) {
    if ((*it)->width_px() == width_px && (*it)->height_px() == height_px) {
      std::unique_ptr<SimRenderer> renderer = std::move(*it);
      free_.erase(it);
      return renderer;
    }
  }
  return nullptr;
}

void SimRendererPool::Give(std::unique_ptr<SimRenderer> renderer) {
  if (renderer == nullptr) return;
  {
    absl::MutexLock lock(&mutex_);
    if (static_cast<int>(free_.size()) < capacity_) {
      free_.push_back(std::move(renderer));
      return;
    }
  }
  // Destroyed outside the lock (it tears down a GL context).
}

int SimRendererPool::size() const {
  absl::MutexLock lock(&mutex_);
  return static_cast<int>(free_.size());
}

}  // namespace exs2d::arm_gateway::sim
