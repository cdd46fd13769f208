#include "services/grounding/backends/classical/scene_cache.h"

#include <utility>

#include "absl/hash/hash.h"
#include "absl/strings/string_view.h"

namespace exs2d::grounding {
namespace {

// Hash of an image's pixel bytes, row by row (a cv::Mat need not be continuous).
uint64_t HashPixels(const cv::Mat& image, uint64_t seed) {
  size_t h = static_cast<size_t>(seed);
  const size_t row_bytes = image.cols * image.elemSize();
  for (int r = 0; r < image.rows; ++r) {
    h = absl::HashOf(h, absl::string_view(reinterpret_cast<const char*>(image.ptr(r)), row_bytes));
  }
  return absl::HashOf(h, image.type(), image.rows, image.cols);
}

}  // namespace

SceneKey MakeSceneKey(const Observation& observation, const WorkspaceBounds& workspace, double pixel_size_m) {
  SceneKey key;
  key.width = observation.color.cols;
  key.height = observation.color.rows;
  key.pixels_hash = HashPixels(observation.depth, HashPixels(observation.color, 0x9e3779b97f4a7c15ull));
  size_t i = 0;
  const CameraIntrinsics& k = observation.intrinsics;
  for (double v : {k.fx, k.fy, k.cx, k.cy}) key.geometry[i++] = v;
  const Eigen::Matrix4d pose = observation.world_from_camera.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) key.geometry[i++] = pose(r, c);
  }
  key.geometry[i++] = observation.min_depth_m;
  key.geometry[i++] = observation.max_depth_m;
  for (double v : {workspace.x_min_m, workspace.x_max_m, workspace.y_min_m, workspace.y_max_m, workspace.z_min_m,
                   workspace.z_max_m}) {
    key.geometry[i++] = v;
  }
  key.geometry[i++] = pixel_size_m;
  return key;
}

std::shared_ptr<const ParsedScene> SceneCache::Find(const SceneKey& key) {
  absl::MutexLock lock(&mutex_);
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->key == key) {
      entries_.splice(entries_.begin(), entries_, it);
      ++hits_;
      return entries_.front().scene;
    }
  }
  ++misses_;
  return nullptr;
}

void SceneCache::Insert(const SceneKey& key, std::shared_ptr<const ParsedScene> scene) {
  if (capacity_ <= 0) return;
  absl::MutexLock lock(&mutex_);
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->key == key) {
      entries_.erase(it);
      break;
    }
  }
  entries_.push_front({key, std::move(scene)});
  while (static_cast<int>(entries_.size()) > capacity_) entries_.pop_back();
}

int64_t SceneCache::hits() const {
  absl::MutexLock lock(&mutex_);
  return hits_;
}

int64_t SceneCache::misses() const {
  absl::MutexLock lock(&mutex_);
  return misses_;
}

}  // namespace exs2d::grounding
