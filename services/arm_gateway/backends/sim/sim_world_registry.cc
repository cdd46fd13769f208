#include "services/arm_gateway/backends/sim/sim_world_registry.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d::arm_gateway::sim {

absl::StatusOr<std::string> SimWorldRegistry::CreateWorld(const SimWorldConfig& config, absl::string_view id) {
  {
    absl::MutexLock lock(&mu_);
    if (static_cast<int>(worlds_.size()) >= max_worlds_) {
      return absl::ResourceExhaustedError(absl::StrCat("sim: at most ", max_worlds_, " worlds"));
    }
    if (!id.empty() && worlds_.find(id) != worlds_.end()) {
      return absl::AlreadyExistsError(absl::StrCat("world_id: '", id, "' already exists"));
    }
  }
  // Build outside the lock: model compilation takes milliseconds and other worlds must stay reachable.
  ASSIGN_OR_RETURN(std::unique_ptr<SimWorld> world, SimWorld::Create(config));
  absl::MutexLock lock(&mu_);
  if (static_cast<int>(worlds_.size()) >= max_worlds_) {
    return absl::ResourceExhaustedError(absl::StrCat("sim: at most ", max_worlds_, " worlds"));
  }
  std::string key(id);
  if (key.empty()) {
    do {
      key = absl::StrCat("world-", next_id_++);
    } while (worlds_.find(key) != worlds_.end());
  } else if (worlds_.find(key) != worlds_.end()) {
    return absl::AlreadyExistsError(absl::StrCat("world_id: '", id, "' already exists"));
  }
  worlds_.emplace(key, std::shared_ptr<SimWorld>(std::move(world)));
  return key;
}

absl::StatusOr<std::shared_ptr<SimWorld>> SimWorldRegistry::GetWorld(absl::string_view id) const {
  absl::MutexLock lock(&mu_);
  auto it = worlds_.find(id);
  if (it == worlds_.end()) return absl::NotFoundError(absl::StrCat("world_id: no world '", id, "'"));
  return it->second;
}

absl::Status SimWorldRegistry::DeleteWorld(absl::string_view id) {
  std::shared_ptr<SimWorld> doomed;
  {
    absl::MutexLock lock(&mu_);
    auto it = worlds_.find(id);
    if (it == worlds_.end()) return absl::NotFoundError(absl::StrCat("world_id: no world '", id, "'"));
    doomed = std::move(it->second);
    worlds_.erase(it);
  }
  // `doomed` is destroyed here, outside the lock, unless another thread still holds it.
  return absl::OkStatus();
}

std::vector<std::string> SimWorldRegistry::WorldIds() const {
  absl::MutexLock lock(&mu_);
  std::vector<std::string> ids;
  for (const auto& [key, world] : worlds_) ids.push_back(key);
  return ids;
}

int SimWorldRegistry::size() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(worlds_.size());
}

}  // namespace exs2d::arm_gateway::sim
