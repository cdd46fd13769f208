// Off-screen RGB-D rendering of a MuJoCo world through OSMesa (software OpenGL, llvmpipe).
//
// The camera is a pinhole with the pose and intrinsics of SimCameraSpec: the OpenGL frustum is set from fx,
// cx, cy and the near/far planes directly (not from a field of view), so a world point X projects to
// u = fx * Xc.x / Xc.z + cx, v = fy * Xc.y / Xc.z + cy, with Xc = X in the optical frame and (u, v) in
// OpenCV's convention: pixel (column i, row j) has its centre at u = i, v = j, row 0 at the top (what
// deprojection as in Ravens' get_pointcloud assumes). Depth is metric, along the optical axis,
// linearised from the OpenGL depth buffer: depth = near * far / (far - z_buffer * (far - near)).
//
// Threading model: OpenGL contexts are bound per thread, and an OSMesa context may be current in only one
// thread at a time. A SimRenderer owns one OSMesa context; every public call makes it current on the calling
// thread and releases it before returning, so a renderer can be used from any thread as long as its calls
// do not overlap (the owning SimWorld serialises them). Different renderers render in parallel. Building and
// freeing MuJoCo's GPU context (mjr_makeContext/mjr_freeContext), which loads the process-wide OpenGL
// function table, is serialised by a process-wide mutex.
//
// Errors: INTERNAL when OSMesa cannot create or bind a context; FAILED_PRECONDITION when Render is called
// before SetModel.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_RENDERER_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_RENDERER_H_

#include <memory>
#include <random>
#include <vector>

#include <mujoco/mujoco.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/arm_gateway/backends/sim/sim_types.h"

namespace exs2d::arm_gateway::sim {

class SimRenderer final {
 public:
  // width/height: the largest image this renderer will produce (the model's offscreen buffer must be at
  // least as large: MJCF <visual><global offwidth offheight>).
  static absl::StatusOr<std::unique_ptr<SimRenderer>> Create(int width_px, int height_px);
  ~SimRenderer();
  SimRenderer(const SimRenderer&) = delete;
  SimRenderer& operator=(const SimRenderer&) = delete;

  // Uploads the model's render assets; call again whenever the model is rebuilt (or the renderer is handed to
  // another world: SimRendererPool).
  absl::Status SetModel(const mjModel* model);

  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }

  // Renders the current state of `data` (kinematics must be up to date: mj_forward or mj_step). Noise is
  // drawn from `noise_rng` when the camera asks for it (may be null when it does not).
  absl::StatusOr<RgbdFrame> Render(const mjModel* model, mjData* data, const SimCameraSpec& camera,
                                   std::mt19937_64* noise_rng);

 private:
  SimRenderer(int width_px, int height_px);
  absl::Status MakeCurrent();
  void ReleaseCurrent();

  int width_px_;
  int height_px_;
  void* context_ = nullptr;  // OSMesaContext; void* keeps GL headers out of this header
  std::vector<unsigned char> window_buffer_;
  bool has_model_ = false;
  mjvScene scene_;
  mjvOption option_;
  mjvCamera free_camera_;
  mjrContext render_context_;
  std::vector<unsigned char> rgb_scratch_;
  std::vector<float> depth_scratch_;
};

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_RENDERER_H_
