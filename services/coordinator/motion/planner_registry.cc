#include "services/coordinator/motion/planner_registry.h"

#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ompl/geometric/planners/rrt/RRTConnect.h"
#include "ompl/geometric/planners/rrt/RRTstar.h"

namespace exs2d::coordinator {

PlannerRegistry& PlannerRegistry::Default() {
  static PlannerRegistry* registry = [] {
    auto* r = new PlannerRegistry();
    (void)r->Register(
        "rrt_connect",
        [](const ompl::base::SpaceInformationPtr& si) {
          return std::make_shared<ompl::geometric::RRTConnect>(si);
        },
        PlannerTraits{true});
    (void)r->Register(
        "rrt_star",
        [](const ompl::base::SpaceInformationPtr& si) {
          return std::make_shared<ompl::geometric::RRTstar>(si);
        },
        PlannerTraits{false});
    return r;
  }();
  return *registry;
}

absl::Status PlannerRegistry::Register(const std::string& name, PlannerFactory factory,
                                       PlannerTraits traits) {
  if (name.empty() || !factory)
    return absl::InvalidArgumentError("planner registration needs a name and a factory");
  if (!entries_.emplace(name, Entry{std::move(factory), traits}).second) {
    return absl::AlreadyExistsError(absl::StrCat("planner \"", name, "\" is already registered"));
  }
  return absl::OkStatus();
}

absl::StatusOr<ompl::base::PlannerPtr> PlannerRegistry::Make(
    absl::string_view name, const ompl::base::SpaceInformationPtr& space_information) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) {
    return absl::NotFoundError(
        absl::StrCat("unknown planner \"", name, "\" (known: ", absl::StrJoin(Names(), ", "), ")"));
  }
  return it->second.factory(space_information);
}

absl::StatusOr<PlannerTraits> PlannerRegistry::Traits(absl::string_view name) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) return absl::NotFoundError(absl::StrCat("unknown planner \"", name, "\""));
  return it->second.traits;
}

std::vector<std::string> PlannerRegistry::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, entry] : entries_) names.push_back(name);
  return names;
}

}  // namespace exs2d::coordinator
