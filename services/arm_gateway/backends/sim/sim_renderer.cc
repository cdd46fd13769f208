#include "services/arm_gateway/backends/sim/sim_renderer.h"

#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"

namespace exs2d::arm_gateway::sim {
namespace {

ABSL_CONST_INIT absl::Mutex g_gl_setup_mutex(absl::kConstInit);

// Enough geoms for two arms and a few dozen multi-box objects.
constexpr int kMaxSceneGeoms = 4000;

}  // namespace

SimRenderer::SimRenderer(int width_px, int height_px) : width_px_(width_px), height_px_(height_px) {
  mjv_defaultScene(&scene_);
  mjv_defaultOption(&option_);
  mjv_defaultCamera(&free_camera_);
  mjr_defaultContext(&render_context_);
}

absl::StatusOr<std::unique_ptr<SimRenderer>> SimRenderer::Create(int width_px, int height_px) {
  if (width_px <= 0 || height_px <= 0) return absl::InvalidArgumentError("renderer: image size must be > 0");
  std::unique_ptr<SimRenderer> renderer(new SimRenderer(width_px, height_px));
  // 24-bit depth: at 1 m with near = 0.01 m the depth step is about 6 um.
  OSMesaContext context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (context == nullptr) return absl::InternalError("renderer: OSMesaCreateContextExt failed");
  renderer->context_ = context;
  renderer->window_buffer_.resize(static_cast<size_t>(width_px) * height_px * 4);
  renderer->rgb_scratch_.resize(static_cast<size_t>(width_px) * height_px * 3);
  renderer->depth_scratch_.resize(static_cast<size_t>(width_px) * height_px);
  return renderer;
}

SimRenderer::~SimRenderer() {
  if (context_ == nullptr) return;
  if (has_model_ && MakeCurrent().ok()) {
    absl::MutexLock lock(&g_gl_setup_mutex);
    mjr_freeContext(&render_context_);
  }
  ReleaseCurrent();
  mjv_freeScene(&scene_);
  OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

absl::Status SimRenderer::MakeCurrent() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), window_buffer_.data(), GL_UNSIGNED_BYTE, width_px_,
                         height_px_)) {
    return absl::InternalError("renderer: OSMesaMakeCurrent failed");
  }
  return absl::OkStatus();
}

void SimRenderer::ReleaseCurrent() { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }

absl::Status SimRenderer::SetModel(const mjModel* model) {
  if (model == nullptr) return absl::InvalidArgumentError("renderer: null model");
  if (model->vis.global.offwidth < width_px_ || model->vis.global.offheight < height_px_) {
    return absl::InvalidArgumentError("renderer: the model's offscreen buffer is smaller than the renderer");
  }
  absl::Status status = MakeCurrent();
  if (!status.ok()) return status;
  {
    absl::MutexLock lock(&g_gl_setup_mutex);
    if (has_model_) mjr_freeContext(&render_context_);
    mjr_defaultContext(&render_context_);
    mjr_makeContext(model, &render_context_, mjFONTSCALE_50);
  }
  mjv_freeScene(&scene_);
  mjv_defaultScene(&scene_);
  mjv_makeScene(model, &scene_, kMaxSceneGeoms);
  mjr_setBuffer(mjFB_OFFSCREEN, &render_context_);
  const bool ok = render_context_.currentBuffer == mjFB_OFFSCREEN;
  ReleaseCurrent();
  if (!ok) return absl::InternalError("renderer: no offscreen framebuffer");
  has_model_ = true;
  return absl::OkStatus();
}

absl::StatusOr<RgbdFrame> SimRenderer::Render(const mjModel* model, mjData* data, const SimCameraSpec& camera,
                                              std::mt19937_64* noise_rng) {
  if (!has_model_) return absl::FailedPreconditionError("renderer: SetModel was not called");
  if (camera.intrinsics.width_px > width_px_ || camera.intrinsics.height_px > height_px_) {
    return absl::InvalidArgumentError("camera: image larger than the renderer");
  }
  const int w = camera.intrinsics.width_px;
  const int h = camera.intrinsics.height_px;
  absl::Status status = MakeCurrent();
  if (!status.ok()) return status;

  mjv_updateScene(model, data, &option_, nullptr, &free_camera_, mjCAT_ALL, &scene_);
  // Pinhole camera from the intrinsics: OpenGL looks along the optical z with up = -optical y.
  const Eigen::Matrix3d r = camera.pose.orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d forward = r.col(2);
  const Eigen::Vector3d up = -r.col(1);
  const double n = camera.intrinsics.depth_min_m;
  for (int eye = 0; eye < 2; ++eye) {
    mjvGLCamera& gl = scene_.camera[eye];
    for (int i = 0; i < 3; ++i) {
      gl.pos[i] = static_cast<float>(camera.pose.position_m[i]);
      gl.forward[i] = static_cast<float>(forward[i]);
      gl.up[i] = static_cast<float>(up[i]);
    }
    gl.frustum_near = static_cast<float>(n);
    gl.frustum_far = static_cast<float>(camera.intrinsics.depth_max_m);
    // Pixel centres at integer coordinates (OpenCV's convention): the image spans u in [-0.5, w - 0.5].
    gl.frustum_top = static_cast<float>(n * (camera.intrinsics.cy_px + 0.5) / camera.intrinsics.fy_px);
    gl.frustum_bottom =
        static_cast<float>(-n * (h - 0.5 - camera.intrinsics.cy_px) / camera.intrinsics.fy_px);
    // Left/right follow from the aspect ratio (fx == fy); only the horizontal centre is free.
    gl.frustum_center =
        static_cast<float>(n * (0.5 * (w - 1) - camera.intrinsics.cx_px) / camera.intrinsics.fx_px);
  }
  const mjrRect viewport = {0, 0, w, h};
  mjr_setBuffer(mjFB_OFFSCREEN, &render_context_);
  mjr_render(viewport, &scene_, &render_context_);
  mjr_readPixels(rgb_scratch_.data(), depth_scratch_.data(), viewport, &render_context_);
  ReleaseCurrent();

  RgbdFrame frame;
  frame.width_px = w;
  frame.height_px = h;
  frame.camera = camera;
  frame.sim_time_s = data->time;
  frame.rgb.resize(static_cast<size_t>(w) * h * 3);
  frame.depth_m.resize(static_cast<size_t>(w) * h);
  const double f = camera.intrinsics.depth_max_m;
  const bool color_noise = camera.color_noise_stddev > 0.0 && noise_rng != nullptr;
  const bool depth_noise = camera.depth_noise_stddev_m > 0.0 && noise_rng != nullptr;
  std::normal_distribution<double> color_dist(0.0, color_noise ? camera.color_noise_stddev : 1.0);
  std::normal_distribution<double> depth_dist(0.0, depth_noise ? camera.depth_noise_stddev_m : 1.0);
  // OpenGL rows run bottom-up; images run top-down.
  for (int row = 0; row < h; ++row) {
    const size_t src_row = static_cast<size_t>(h - 1 - row) * w;
    const size_t dst_row = static_cast<size_t>(row) * w;
    if (color_noise) {
      for (int i = 0; i < 3 * w; ++i) {
        const double v = rgb_scratch_[3 * src_row + i] + color_dist(*noise_rng);
        frame.rgb[3 * dst_row + i] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
    } else {
      std::memcpy(&frame.rgb[3 * dst_row], &rgb_scratch_[3 * src_row], 3 * static_cast<size_t>(w));
    }
    for (int col = 0; col < w; ++col) {
      const double z = depth_scratch_[src_row + col];
      double depth = n * f / (f - z * (f - n));
      if (depth_noise) depth += depth_dist(*noise_rng);
      frame.depth_m[dst_row + col] = static_cast<float>(depth);
    }
  }
  return frame;
}

}  // namespace exs2d::arm_gateway::sim
