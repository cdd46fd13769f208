// The gRPC adapter of exs2d.coordination.v1.CoordinationService over the scheduler (scheduling/) and the
// round planner (motion/). Converts (RoundRequestFromProto: obstacles from the scene objects, the grounder's
// object ids, predicted places of pipelined subtasks), answers which subtasks to ground now and next
// (FindGroundingCandidates), and maps the request's allocation mode and planner to a RoundPlanner (one per
// combination, built on first use and kept).
//
// Thread-safety: RoundPlanner::PlanRound is const and thread-safe; the planner cache is guarded.
#ifndef EXS2D_SERVICES_COORDINATOR_COORDINATION_SERVICE_H_
#define EXS2D_SERVICES_COORDINATOR_COORDINATION_SERVICE_H_

#include <map>
#include <memory>
#include <string>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "common/cell/cell_model.h"
#include "exs2d/coordination/v1/coordination.grpc.pb.h"
#include "services/coordinator/motion/round_planner.h"

namespace exs2d::coordinator {

struct CoordinatorOptions {
  RoundPlannerOptions planner;           // Defaults for every request.
  double max_planning_time_s = 5.0;      // Upper bound on a request's planning_time_s.
};

class CoordinationServiceImpl final : public exs2d::coordination::v1::CoordinationService::Service {
 public:
  CoordinationServiceImpl(std::shared_ptr<const cell::CellModel> cell, CoordinatorOptions options);

  grpc::Status ComputeLevels(grpc::ServerContext* context, const exs2d::coordination::v1::ComputeLevelsRequest* request,
                             exs2d::coordination::v1::ComputeLevelsResponse* response) override;
  grpc::Status PlanRound(grpc::ServerContext* context, const exs2d::coordination::v1::PlanRoundRequest* request,
                         exs2d::coordination::v1::PlanRoundResponse* response) override;
  grpc::Status PlanSchedule(grpc::ServerContext* context, const exs2d::coordination::v1::PlanScheduleRequest* request,
                            exs2d::coordination::v1::PlanScheduleResponse* response) override;

 private:
  absl::StatusOr<const RoundPlanner*> PlannerFor(AllocationMode mode, const std::string& planner, double timeout_s);

  std::shared_ptr<const cell::CellModel> cell_;
  CoordinatorOptions options_;
  absl::Mutex mutex_;
  std::map<std::tuple<int, std::string, double>, std::unique_ptr<RoundPlanner>> planners_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_COORDINATION_SERVICE_H_
