#include "services/grounding/observation_store.h"

#include <utility>

namespace exs2d::grounding {

void ObservationStore::Put(const std::string& id, std::shared_ptr<const Observation> observation) {
  if (capacity_ <= 0 || observation == nullptr) return;
  absl::MutexLock lock(&mutex_);
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->id == id) {
      entries_.erase(it);
      break;
    }
  }
  entries_.push_front({id, std::move(observation)});
  while (static_cast<int>(entries_.size()) > capacity_) entries_.pop_back();
}

std::shared_ptr<const Observation> ObservationStore::Find(const std::string& id) {
  absl::MutexLock lock(&mutex_);
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->id == id) {
      entries_.splice(entries_.begin(), entries_, it);
      ++hits_;
      return entries_.front().observation;
    }
  }
  ++misses_;
  return nullptr;
}

int64_t ObservationStore::hits() const {
  absl::MutexLock lock(&mutex_);
  return hits_;
}

int64_t ObservationStore::misses() const {
  absl::MutexLock lock(&mutex_);
  return misses_;
}

}  // namespace exs2d::grounding
