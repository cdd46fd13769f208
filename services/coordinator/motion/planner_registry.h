// OMPL planners chosen by name (CONVENTIONS: "planner chosen by name from a registry"):
//   "rrt_connect"  RRTConnect (default; the caller shortcuts its path with PathSimplifier),
//   "rrt_star"     RRT* (the paper's; runs its whole time budget unless a cost threshold is set).
// Further planners can be registered at start-up.
//
// Thread-safety: Default() is built once; Register must not race with Make.
// Status codes: Make returns NOT_FOUND naming the unknown planner (and the known ones); Register returns
// ALREADY_EXISTS for a taken name, INVALID_ARGUMENT for an empty name or factory.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_PLANNER_REGISTRY_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_PLANNER_REGISTRY_H_

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ompl/base/Planner.h"
#include "ompl/base/SpaceInformation.h"

namespace exs2d::coordinator {

struct PlannerTraits {
  // True when the planner returns as soon as it finds a path (then the caller shortcuts it); false for
  // asymptotically optimal planners that use the whole budget.
  bool returns_first_solution = true;
};

using PlannerFactory = std::function<ompl::base::PlannerPtr(const ompl::base::SpaceInformationPtr&)>;

class PlannerRegistry final {
 public:
  // The registry with "rrt_connect" and "rrt_star".
  static PlannerRegistry& Default();

  absl::Status Register(const std::string& name, PlannerFactory factory, PlannerTraits traits = {});
  absl::StatusOr<ompl::base::PlannerPtr> Make(absl::string_view name,
                                              const ompl::base::SpaceInformationPtr& space_information) const;
  absl::StatusOr<PlannerTraits> Traits(absl::string_view name) const;
  std::vector<std::string> Names() const;

 private:
  struct Entry {
    PlannerFactory factory;
    PlannerTraits traits;
  };
  std::map<std::string, Entry, std::less<>> entries_;
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_PLANNER_REGISTRY_H_
