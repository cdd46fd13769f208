// Renderers of deleted worlds, kept for the next world. The gateway creates a world per task, and a world's
// first capture used to create its own renderer: an OSMesa context, MuJoCo's GL resources and llvmpipe's
// first shader compilations, 10-25 ms more than a later capture (75 ms for the process's very first). A
// pooled renderer only gets SetModel (the new world's assets) before its first frame. Frames are the same
// either way: SetModel rebuilds every MuJoCo GL resource, and Render sets the camera and viewport on every
// call.
//
// Thread-safety: thread-safe (one mutex). A renderer is used by one world at a time; Take hands it over.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_RENDERER_POOL_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_RENDERER_POOL_H_

#include <memory>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "services/arm_gateway/backends/sim/sim_renderer.h"

namespace exs2d::arm_gateway::sim {

class SimRendererPool final {
 public:
  // The process-wide pool (worlds of every registry share it).
  static SimRendererPool& Global();

  explicit SimRendererPool(int capacity) : capacity_(capacity) {}

  // A kept renderer of exactly this size, or nullptr (the caller creates one). SetModel before rendering.
  std::unique_ptr<SimRenderer> Take(int width_px, int height_px);
  // Keeps `renderer` for a later Take; beyond the capacity it is destroyed.
  void Give(std::unique_ptr<SimRenderer> renderer);

  int size() const;

 private:
  const int capacity_;
  mutable absl::Mutex mutex_;
  std::vector<std::unique_ptr<SimRenderer>> free_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_RENDERER_POOL_H_
