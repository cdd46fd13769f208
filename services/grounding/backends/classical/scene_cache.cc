#include "services/grounding/backends/classical/scene_cache.h"

#include <exception>
#include <utility>

#include "absl/hash/hash.h"
#include "absl/strings/str_cat.h"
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
  key.width = observation.color_rgb8.cols;
  key.height = observation.color_rgb8.rows;
  key.pixels_hash =
      HashPixels(observation.depth_m, HashPixels(observation.color_rgb8, 0x9e3779b97f4a7c15ull));
  size_t i = 0;
  const geometry::CameraIntrinsics& k = observation.intrinsics;
  for (double v : {k.fx_px, k.fy_px, k.cx_px, k.cy_px}) key.geometry[i++] = v;
  const Eigen::Matrix4d pose = observation.camera_in_world.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) key.geometry[i++] = pose(r, c);
  }
  key.geometry[i++] = k.depth_min_m;
  key.geometry[i++] = k.depth_max_m;
  for (double v : {workspace.x_min_m, workspace.x_max_m, workspace.y_min_m, workspace.y_max_m, workspace.z_min_m,
                   workspace.z_max_m}) {
    key.geometry[i++] = v;
  }
  key.geometry[i++] = pixel_size_m;
  return key;
}

absl::StatusOr<std::shared_ptr<const ParsedScene>> SceneCache::GetOrParse(const SceneKey& key, const Parse& parse) {
  if (capacity_ <= 0) {
    {
      absl::MutexLock lock(&mutex_);
      ++misses_;
    }
    absl::StatusOr<ParsedScene> parsed = parse();
    if (!parsed.ok()) return parsed.status();
    return std::make_shared<const ParsedScene>(std::move(*parsed));
  }
  std::shared_ptr<InFlight> mine;
  {
    absl::MutexLock lock(&mutex_);
    if (std::shared_ptr<const ParsedScene> cached = FindLocked(key)) return cached;
    for (const std::shared_ptr<InFlight>& other : in_flight_) {
      if (other->key == key) {
        ++coalesced_;
        const std::shared_ptr<InFlight> wait_for = other;
        mutex_.Await(absl::Condition(
            +[](InFlight* flight) { return flight->done; }, wait_for.get()));
        return wait_for->result;
      }
    }
    ++misses_;
    mine = std::make_shared<InFlight>();
    mine->key = key;
    in_flight_.push_back(mine);
  }
  absl::StatusOr<ParsedScene> parsed = absl::InternalError("scene parse threw");
  try {
    parsed = parse();
  } catch (const std::exception& e) {
    // Never leave waiters behind on a parse that did not return.
    parsed = absl::InternalError(absl::StrCat("scene parse threw: ", e.what()));
  }
  absl::StatusOr<std::shared_ptr<const ParsedScene>> result =
      parsed.ok() ? absl::StatusOr<std::shared_ptr<const ParsedScene>>(
                        std::make_shared<const ParsedScene>(std::move(*parsed)))
                  : absl::StatusOr<std::shared_ptr<const ParsedScene>>(parsed.status());
  absl::MutexLock lock(&mutex_);
  if (result.ok()) InsertLocked(key, *result);
  mine->result = result;
  mine->done = true;  // Waiters re-check their condition when the lock is released.
  in_flight_.remove(mine);
  return result;
}

std::shared_ptr<const ParsedScene> SceneCache::Find(const SceneKey& key) {
  absl::MutexLock lock(&mutex_);
  std::shared_ptr<const ParsedScene> found = FindLocked(key);
  if (found == nullptr) ++misses_;
  return found;
}

std::shared_ptr<const ParsedScene> SceneCache::FindLocked(const SceneKey& key) {
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->key == key) {
      entries_.splice(entries_.begin(), entries_, it);
      ++hits_;
      return entries_.front().scene;
    }
  }
  return nullptr;
}

void SceneCache::Insert(const SceneKey& key, std::shared_ptr<const ParsedScene> scene) {
  absl::MutexLock lock(&mutex_);
  InsertLocked(key, std::move(scene));
}

void SceneCache::InsertLocked(const SceneKey& key, std::shared_ptr<const ParsedScene> scene) {
  if (capacity_ <= 0) return;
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

int64_t SceneCache::coalesced() const {
  absl::MutexLock lock(&mutex_);
  return coalesced_;
}

}  // namespace exs2d::grounding
