// The closed loop of TaskRunner against a toy cell: the four services are in-process doubles on one loopback
// server (port 0) sharing a small world of blocks and zones, so each test can see what the runner asked and
// what the arms did. Proves, without MuJoCo or a planner: a faulted arm is dropped and the task goes on with the
// other (issue 7), relay legs leave their subtask pending (issue 7 item 4), a task whose set-up fails still
// streams TaskAccepted then TaskFinished, and grounding started alongside the description is reused, never
// repeated.
#include "services/orchestrator/task_runner.h"

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "common/image/image_codec.h"
#include "google/protobuf/util/message_differencer.h"
#include "services/orchestrator/event_log.h"
#include "services/orchestrator/store/task_store.h"

namespace exs2d::orchestrator {
namespace {

namespace arm = ::exs2d::arm::v1;
namespace common = ::exs2d::common::v1;
namespace coordination = ::exs2d::coordination::v1;
namespace grounding = ::exs2d::grounding::v1;
namespace subtask = ::exs2d::subtask::v1;
using ::testing::HasSubstr;

struct ToyObject {
  std::string id;
  common::ObjectCategory category;
  std::string color;
  double x_m;
  double y_m;
  bool unseen = false;  // The camera no longer finds it (DescribeScene and GroundSubtask leave it out).
  double yaw_rad = 0.0;
  double yaw_symmetry_rad = 0.0;  // DescribeScene's SceneObject.yaw_symmetry_rad (0: unknown).
};

// The world the doubles share. Observations carry their capture index as capture_time seconds, so grounding
// and description answer from the scene as it was at that capture.
struct ToyCell {
  absl::Mutex mutex;
  std::vector<ToyObject> objects;
  std::map<int64_t, std::vector<ToyObject>> snapshots;
  int64_t captures = 0;
  std::vector<std::string> colors;  // One block and one zone of each; one subtask per color.

  // Fault injection, as the sim gateway's sim.fault_injection: once `fault_after_rounds` rounds completed, the
  // next round in which `fault_arm` moves faults it halfway; it stays faulted.
  std::string fault_arm;
  int fault_after_rounds = -1;
  int rounds_completed = 0;
  std::set<std::string> faulted_arms;
  std::vector<std::string> faulted_arm_commanded;  // Rounds that still tried to move a faulted arm.
  std::vector<arm::ExecuteRoundRequest> round_requests;  // Every ExecuteRound, as received.
  bool coordinator_ignores_exclusions = false;
  bool coordinator_moves_excluded_arms = false;  // Respects exclusions in the assignments only.

  // Relay legs: a subtask listed here gets a relay leg first, by one arm, then its final leg by the other.
  std::set<std::string> relay_subtasks;
  std::map<std::string, std::string> relayed_by;  // subtask -> arm of its relay leg
  double relay_x_m = 0.0;
  double relay_y_m = 0.05;
  double relay_miss_m = 0.0;  // How far from the relay point the object is actually released.

  // Observation ids: DescribeScene names each capture "toy-<index>" and GroundSubtask accepts that name
  // instead of the frame; ids listed as forgotten get FAILED_PRECONDITION (another replica, or evicted).
  bool grounding_keeps_observations = false;
  std::set<int64_t> forgotten_observations;
  int ground_calls_with_frame = 0;
  int ground_calls_by_id = 0;
  int ground_calls_refused = 0;

  // Per-subtask failures: subtasks the grounder never finds (NOT_FOUND naming it), subtasks the coordinator
  // reports unplannable (with this reason), and precedence edges of the toy plan (subtask -> predecessors).
  std::set<std::string> ungroundable;
  std::map<std::string, std::string> unplannable;
  // PlanRound fails as a whole (FAILED_PRECONDITION) naming this subtask in its PlanRoundFailure trailer,
  // every time the subtask is among the request's grounded actions.
  std::string plan_fails_naming;
  bool plan_failure_lasts = false;  // ... and says that the failure lasts (PlanRoundFailure.lasting).
  std::map<std::string, std::vector<std::string>> predecessors;
  // Simultaneity groups of the toy plan (subtask -> group), and subtasks whose object is released 10 cm off
  // its place the next time they are executed (once each).
  std::map<std::string, std::string> groups;
  std::set<std::string> miss_once;
  // Subtasks whose object lands turned this far from its target's yaw the next time they are executed (once
  // each); otherwise a placed object takes its target's yaw (a kit piece lying in its hole).
  std::map<std::string, double> turned_once_rad;
  // What the subtasks put their blocks in (zones, or bowls: objects that are always at their own place), and
  // subtasks whose block the camera loses once it is placed (a lid that lands tilted reads as its bowl).
  common::ObjectCategory target_category = common::OBJECT_CATEGORY_ZONE;
  std::set<std::string> unseen_once_placed;
  // Every GenerateSubtasks after the first answers this (a replan the scene makes impossible).
  grpc::Status replan_status;
  int generate_calls = 0;

  // Dependency outages: once `outage_after_rounds` rounds completed, the next `outage_calls` calls of
  // `outage_method` ("GroundSubtask", "PlanRound", ...) fail UNAVAILABLE (-1: every call from then on).
  std::string outage_method;
  int outage_after_rounds = 0;
  int outage_calls = 0;
  int outage_failures = 0;  // Calls failed so far.
  // ExecuteRound: once this many rounds completed, the next round's stream breaks UNAVAILABLE before its
  // result, after moving the objects (the result alone is lost) or before (the gateway went away first).
  int lose_round_result_after = -1;
  bool lost_round_moves = true;
  // PlanRound stalls this long (or until the call is cancelled); plan_calls counts the calls that began.
  absl::Duration plan_delay;
  int plan_calls = 0;

  // GetCellModel reports these end effectors, one per arm ("left", "right"); empty: none (an older gateway).
  // Every GroundSubtask's end_effector, as received.
  std::vector<common::EndEffector> arm_end_effectors;
  std::vector<common::EndEffector> grounded_with;

  // Set-up failures.
  grpc::Status create_world_status;
  grpc::Status reset_world_status;
  grpc::Status first_capture_status;

  // What EvaluateWorld answers (a simulated cell's ground truth): reward 1 unless a test says otherwise.
  arm::EvaluateWorldResponse evaluation;

  // What the runner asked.
  std::vector<coordination::PlanRoundRequest> plan_requests;
  std::vector<coordination::PlanRoundResponse> plans;
  std::multiset<std::pair<int64_t, std::string>> groundings;  // (capture index, subtask id)
  std::map<std::string, common::GroundedAction> planned_actions;
  int stops = 0;
  std::string jpeg_frame;  // 640 x 480 color image every capture carries.
  std::vector<std::vector<std::string>> commanded_arms;  // Per executed round: the arms in its trajectory.
};

// True when this call of `method` is to fail UNAVAILABLE (see ToyCell's outages). Call with cell->mutex held.
bool InjectOutage(ToyCell* cell, const std::string& method) {
  if (cell->outage_method != method || cell->rounds_completed < cell->outage_after_rounds) return false;
  if (cell->outage_calls >= 0 && cell->outage_failures >= cell->outage_calls) return false;
  ++cell->outage_failures;
  return true;
}

ToyObject* FindObject(std::vector<ToyObject>& objects, common::ObjectCategory category, const std::string& color) {
  for (ToyObject& object : objects) {
    if (!object.unseen && object.category == category && object.color == color) return &object;
  }
  return nullptr;
}

common::Pose PoseAt(double x, double y, double z) {
  common::Pose pose;
  pose.set_frame("world");
  pose.mutable_position_m()->set_x(x);
  pose.mutable_position_m()->set_y(y);
  pose.mutable_position_m()->set_z(z);
  pose.mutable_orientation()->set_w(1.0);
  return pose;
}

class ToyArmGateway final : public arm::ArmGatewayService::Service {
 public:
  explicit ToyArmGateway(ToyCell* cell) : cell_(cell) {}

  grpc::Status CreateWorld(grpc::ServerContext*, const arm::CreateWorldRequest*,
                           arm::CreateWorldResponse* response) override {
    absl::MutexLock lock(&cell_->mutex);
    if (!cell_->create_world_status.ok()) return cell_->create_world_status;
    response->set_world_id("toy-world");
    return grpc::Status::OK;
  }
  grpc::Status ResetWorld(grpc::ServerContext*, const arm::ResetWorldRequest*,
                          arm::ResetWorldResponse* response) override {
    absl::MutexLock lock(&cell_->mutex);
    if (!cell_->reset_world_status.ok()) return cell_->reset_world_status;
    response->set_instruction("put each block in the zone of its color");
    return grpc::Status::OK;
  }
  grpc::Status DeleteWorld(grpc::ServerContext*, const arm::DeleteWorldRequest*, arm::DeleteWorldResponse*) override {
    return grpc::Status::OK;
  }
  grpc::Status EvaluateWorld(grpc::ServerContext*, const arm::EvaluateWorldRequest*,
                             arm::EvaluateWorldResponse* response) override {
    absl::MutexLock lock(&cell_->mutex);
    *response = cell_->evaluation;
    return grpc::Status::OK;
  }
  grpc::Status GetCellModel(grpc::ServerContext*, const arm::GetCellModelRequest*,
                            arm::GetCellModelResponse* response) override {
    absl::MutexLock lock(&cell_->mutex);
    response->set_cell_id("toy");
    const char* names[] = {"left", "right"};
    for (size_t a = 0; a < cell_->arm_end_effectors.size() && a < 2; ++a) {
      arm::ArmModel* model = response->add_arms();
      model->set_name(names[a]);
      *model->mutable_end_effector() = cell_->arm_end_effectors[a];
    }
    return grpc::Status::OK;
  }
  grpc::Status Capture(grpc::ServerContext*, const arm::CaptureRequest*, arm::CaptureResponse* response) override {
    absl::MutexLock lock(&cell_->mutex);
    if (cell_->captures == 0 && !cell_->first_capture_status.ok()) return cell_->first_capture_status;
    const int64_t index = ++cell_->captures;
    cell_->snapshots[index] = cell_->objects;
    response->mutable_observation()->mutable_capture_time()->set_seconds(index);
    common::Image* color = response->mutable_observation()->mutable_color();
    color->set_width(640);
    color->set_height(480);
    color->set_encoding(common::IMAGE_ENCODING_JPEG);
    color->set_data(cell_->jpeg_frame);
    return grpc::Status::OK;
  }
  grpc::Status ListArms(grpc::ServerContext*, const arm::ListArmsRequest*, arm::ListArmsResponse* response) override {
    absl::MutexLock lock(&cell_->mutex);
    for (const std::string name : {"left", "right"}) {
      common::ArmState* state = response->add_arms();
      state->set_name(name);
      if (cell_->faulted_arms.count(name) != 0) {
        state->mutable_fault()->set_faulted(true);
        state->mutable_fault()->set_reason("injected fault (latched)");
      }
    }
    return grpc::Status::OK;
  }
  grpc::Status Stop(grpc::ServerContext*, const arm::StopRequest*, arm::StopResponse*) override {
    absl::MutexLock lock(&cell_->mutex);
    ++cell_->stops;
    return grpc::Status::OK;
  }
  // Moves each assigned arm's object to its place (or relay point); an injected fault drops it halfway.
  grpc::Status ExecuteRound(grpc::ServerContext*, const arm::ExecuteRoundRequest* request,
                            grpc::ServerWriter<arm::ExecuteRoundResponse>* writer) override {
    arm::ExecuteRoundResponse response;
    response.set_round_id(request->round_id());
    response.set_sequence(1);
    arm::RoundResult* result = response.mutable_result();
    {
      absl::MutexLock lock(&cell_->mutex);
      cell_->round_requests.push_back(*request);
      if (cell_->plans.empty()) return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "no plan");
      const coordination::PlanRoundResponse& plan = cell_->plans.back();
      // Like the sim gateway: a trajectory that names a faulted arm is refused, even one holding it still.
      std::vector<std::string> commanded;
      for (const common::ArmTrajectory& trajectory : request->trajectory().arms()) {
        commanded.push_back(trajectory.arm());
        if (cell_->faulted_arms.count(trajectory.arm()) != 0) {
          cell_->faulted_arm_commanded.push_back(request->round_id());
          return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                              absl::StrCat("arm ", trajectory.arm(), " is faulted"));
        }
      }
      cell_->commanded_arms.push_back(commanded);
      const bool lose_result =
          cell_->lose_round_result_after >= 0 && cell_->rounds_completed == cell_->lose_round_result_after;
      if (lose_result && !cell_->lost_round_moves) {
        ++cell_->rounds_completed;
        return grpc::Status(grpc::StatusCode::UNAVAILABLE, "toy: gateway connection reset");
      }
      for (const std::string name : {"left", "right"}) {
        arm::ArmRoundResult* arm_result = result->add_arms();
        arm_result->set_arm(name);
        arm_result->set_outcome(arm::ARM_OUTCOME_IDLE);
        const coordination::Assignment* assignment = nullptr;
        for (const coordination::Assignment& a : plan.assignments()) {
          if (a.arm() == name) assignment = &a;
        }
        if (assignment == nullptr) continue;
        if (cell_->faulted_arms.count(name) != 0) {
          cell_->faulted_arm_commanded.push_back(request->round_id());
          arm_result->set_outcome(arm::ARM_OUTCOME_FAULTED);
          arm_result->set_reason("arm is faulted");
          continue;
        }
        const common::GroundedAction& action = cell_->planned_actions[assignment->subtask_id()];
        ToyObject* object = nullptr;
        for (ToyObject& candidate : cell_->objects) {
          if (candidate.category == common::OBJECT_CATEGORY_BLOCK &&
              std::hypot(candidate.x_m - action.pick_pose().position_m().x(),
                         candidate.y_m - action.pick_pose().position_m().y()) < 1e-6) {
            object = &candidate;
          }
        }
        if (object == nullptr) return grpc::Status(grpc::StatusCode::INTERNAL, "nothing at the pick pose");
        const common::Pose& place = assignment->relay() ? assignment->relay_place_pose() : action.place_pose();
        if (name == cell_->fault_arm && cell_->fault_after_rounds >= 0 &&
            cell_->rounds_completed >= cell_->fault_after_rounds) {
          object->x_m = 0.5 * (object->x_m + place.position_m().x());
          object->y_m = 0.5 * (object->y_m + place.position_m().y());
          cell_->faulted_arms.insert(name);
          arm_result->set_outcome(arm::ARM_OUTCOME_FAULTED);
          arm_result->set_reason("injected fault: the arm stopped partway and dropped what it held");
          continue;
        }
        object->x_m = place.position_m().x() + (assignment->relay() ? cell_->relay_miss_m : 0.0);
        object->y_m = place.position_m().y();
        for (const ToyObject& target : cell_->objects) {
          if (target.category == cell_->target_category &&
              std::hypot(target.x_m - object->x_m, target.y_m - object->y_m) < 1e-6) {
            object->yaw_rad = target.yaw_rad;
          }
        }
        if (auto turned = cell_->turned_once_rad.find(assignment->subtask_id());
            turned != cell_->turned_once_rad.end()) {
          object->yaw_rad += turned->second;
          cell_->turned_once_rad.erase(turned);
        }
        if (cell_->miss_once.erase(assignment->subtask_id()) != 0) object->y_m += 0.10;
        if (cell_->unseen_once_placed.count(assignment->subtask_id()) != 0) object->unseen = true;
        arm_result->set_outcome(arm::ARM_OUTCOME_COMPLETED);
      }
      ++cell_->rounds_completed;
      result->set_motion_time_s(1.0);
      if (lose_result) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "toy: gateway connection reset");
    }
    writer->Write(response);
    return grpc::Status::OK;
  }

 private:
  ToyCell* cell_;
};

class ToyGrounding final : public grounding::GroundingService::Service {
 public:
  explicit ToyGrounding(ToyCell* cell) : cell_(cell) {}

  grpc::Status DescribeScene(grpc::ServerContext*, const grounding::DescribeSceneRequest* request,
                             grounding::DescribeSceneResponse* response) override {
    absl::MutexLock lock(&cell_->mutex);
    for (const ToyObject& object : cell_->snapshots[request->observation().capture_time().seconds()]) {
      if (object.unseen) continue;
      common::SceneObject* out = response->mutable_scene()->add_objects();
      out->set_id(object.id);
      out->set_category(object.category);
      out->set_color(object.color);
      out->mutable_pose()->set_x_m(object.x_m);
      out->mutable_pose()->set_y_m(object.y_m);
      out->mutable_pose()->set_yaw_rad(object.yaw_rad);
      out->set_yaw_symmetry_rad(object.yaw_symmetry_rad);
      const bool block = object.category == common::OBJECT_CATEGORY_BLOCK;
      out->set_top_height_m(block ? 0.04 : 0.001);
      out->mutable_size_m()->set_x(block ? 0.04 : 0.12);
      out->mutable_size_m()->set_y(block ? 0.04 : 0.12);
      out->mutable_size_m()->set_z(block ? 0.04 : 0.001);
    }
    response->mutable_scene()->set_text("toy scene");
    if (cell_->grounding_keeps_observations) {
      response->set_observation_id(absl::StrCat("toy-", request->observation().capture_time().seconds()));
    }
    return grpc::Status::OK;
  }
  grpc::Status GroundSubtask(grpc::ServerContext*, const grounding::GroundSubtaskRequest* request,
                             grounding::GroundSubtaskResponse* response) override {
    absl::MutexLock lock(&cell_->mutex);
    if (InjectOutage(cell_, "GroundSubtask"))
      return grpc::Status(grpc::StatusCode::UNAVAILABLE, "toy: replica down");
    cell_->grounded_with.push_back(request->end_effector());
    int64_t index = request->observation().capture_time().seconds();
    if (request->has_observation()) {
      ++cell_->ground_calls_with_frame;
    } else {
      int64_t kept = -1;
      if (!cell_->grounding_keeps_observations || !absl::StartsWith(request->observation_id(), "toy-") ||
          !absl::SimpleAtoi(request->observation_id().substr(4), &kept)) {
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "observation.color: required");
      }
      if (cell_->forgotten_observations.count(kept) != 0) {
        ++cell_->ground_calls_refused;
        return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "observation_id: not held by this replica");
      }
      ++cell_->ground_calls_by_id;
      index = kept;
    }
    cell_->groundings.insert({index, request->subtask().id()});
    if (cell_->ungroundable.count(request->subtask().id()) != 0) {
      return grpc::Status(grpc::StatusCode::NOT_FOUND,
                          absl::StrCat("toy: no ", request->subtask().pick().color(), " block in view"));
    }
    std::vector<ToyObject>& scene = cell_->snapshots[index];
    ToyObject* pick = FindObject(scene, request->subtask().pick().category(), request->subtask().pick().color());
    ToyObject* target = FindObject(scene, request->subtask().target().category(), request->subtask().target().color());
    if (pick == nullptr || target == nullptr) return grpc::Status(grpc::StatusCode::NOT_FOUND, "object not seen");
    common::GroundedAction* action = response->mutable_action();
    action->set_subtask_id(request->subtask().id());
    *action->mutable_pick_pose() = PoseAt(pick->x_m, pick->y_m, 0.04);
    *action->mutable_place_pose() = PoseAt(target->x_m, target->y_m, 0.04);
    action->set_object_height_m(0.04);
    response->mutable_pick_mask()->set_object_id(pick->id);
    response->mutable_place_mask()->set_object_id(target->id);
    return grpc::Status::OK;
  }

 private:
  ToyCell* cell_;
};

class ToySubtaskGenerator final : public subtask::SubtaskService::Service {
 public:
  explicit ToySubtaskGenerator(ToyCell* cell) : cell_(cell) {}

  grpc::Status GenerateSubtasks(grpc::ServerContext*, const subtask::GenerateSubtasksRequest*,
                                subtask::GenerateSubtasksResponse* response) override {
    absl::MutexLock lock(&cell_->mutex);
    if (++cell_->generate_calls > 1 && !cell_->replan_status.ok()) return cell_->replan_status;
    for (const std::string& color : cell_->colors) {
      common::Subtask* s = response->mutable_dag()->add_subtasks();
      s->set_id(color);
      const bool bowl = cell_->target_category == common::OBJECT_CATEGORY_BOWL;
      s->set_text(absl::StrCat("put the ", color, " block in the ", color, bowl ? " bowl" : " zone"));
      s->mutable_pick()->set_category(common::OBJECT_CATEGORY_BLOCK);
      s->mutable_pick()->set_color(color);
      s->mutable_target()->set_category(cell_->target_category);
      s->mutable_target()->set_color(color);
      for (const std::string& predecessor : cell_->predecessors[color]) s->add_predecessors(predecessor);
      if (auto group = cell_->groups.find(color); group != cell_->groups.end())
        s->set_simultaneity_group(group->second);
    }
    response->set_backend("toy");
    return grpc::Status::OK;
  }

 private:
  ToyCell* cell_;
};

// Ready actions to the free arms in order, one each. A relay subtask's first leg is a relay; its final leg
// goes to the other arm.
class ToyCoordinator final : public coordination::CoordinationService::Service {
 public:
  explicit ToyCoordinator(ToyCell* cell) : cell_(cell) {}

  grpc::Status ComputeLevels(grpc::ServerContext*, const coordination::ComputeLevelsRequest* request,
                             coordination::ComputeLevelsResponse* response) override {
    const std::set<std::string> done(request->done_subtask_ids().begin(), request->done_subtask_ids().end());
    const std::set<std::string> failed(request->failed_subtask_ids().begin(),
                                       request->failed_subtask_ids().end());
    uint32_t left = 0;
    for (const common::Subtask& s : request->dag().subtasks()) {
      if (done.count(s.id()) != 0) continue;
      ++left;
      if (failed.count(s.id()) != 0) continue;
      if (!std::all_of(s.predecessors().begin(), s.predecessors().end(),
                       [&](const std::string& p) { return done.count(p) != 0; })) {
        continue;
      }
      response->add_ready_subtask_ids(s.id());
      response->add_grounding_candidate_ids(s.id());
    }
    response->set_rounds_lower_bound((left + 1) / 2);
    return grpc::Status::OK;
  }
  grpc::Status PlanRound(grpc::ServerContext* context, const coordination::PlanRoundRequest* request,
                         coordination::PlanRoundResponse* response) override {
    absl::Duration delay;
    {
      absl::MutexLock lock(&cell_->mutex);
      ++cell_->plan_calls;
      delay = cell_->plan_delay;
    }
    // A stalled coordinator: it answers late, unless the caller gives up first.
    for (const absl::Time until = absl::Now() + delay; absl::Now() < until && !context->IsCancelled();) {
      absl::SleepFor(absl::Milliseconds(5));
    }
    absl::MutexLock lock(&cell_->mutex);
    if (InjectOutage(cell_, "PlanRound"))
      return grpc::Status(grpc::StatusCode::UNAVAILABLE, "toy: restarting");
    cell_->plan_requests.push_back(*request);
    for (const coordination::ActionWithObjects& grounded : request->grounded_actions()) {
      if (cell_->plan_fails_naming.empty() || grounded.action().subtask_id() != cell_->plan_fails_naming)
        continue;
      coordination::PlanRoundFailure failure;
      coordination::UnplannableSubtask* named = failure.add_subtasks();
      named->set_subtask_id(cell_->plan_fails_naming);
      named->set_reason("toy: cannot run together");
      failure.set_lasting(cell_->plan_failure_lasts);
      context->AddTrailingMetadata("exs2d-plan-round-failure-bin", failure.SerializeAsString());
      return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                          absl::StrCat("toy: ", cell_->plan_fails_naming, " cannot run together"));
    }
    const std::set<std::string> excluded(request->excluded_arms().begin(), request->excluded_arms().end());
    std::vector<std::string> free_arms;
    for (const common::ArmState& state : request->arms()) {
      if (excluded.count(state.name()) == 0 || cell_->coordinator_ignores_exclusions) free_arms.push_back(state.name());
    }
    for (const coordination::ActionWithObjects& grounded : request->grounded_actions()) {
      const common::GroundedAction& action = grounded.action();
      if (free_arms.empty()) break;
      const std::string& id = action.subtask_id();
      auto unplannable = cell_->unplannable.find(id);
      if (unplannable != cell_->unplannable.end()) {
        coordination::UnplannableSubtask* out = response->add_unplannable_subtasks();
        out->set_subtask_id(id);
        out->set_reason(unplannable->second);
        continue;
      }
      cell_->planned_actions[id] = action;
      coordination::Assignment* assignment = response->add_assignments();
      assignment->set_subtask_id(id);
      auto relayed = cell_->relayed_by.find(id);
      auto arm_it = free_arms.begin();
      if (relayed != cell_->relayed_by.end()) {
        // The final leg: by the arm that did not carry the relay leg, when it is free.
        auto other = std::find_if(free_arms.begin(), free_arms.end(),
                                  [&](const std::string& name) { return name != relayed->second; });
        if (other != free_arms.end()) arm_it = other;
      }
      assignment->set_arm(*arm_it);
      if (cell_->relay_subtasks.count(id) != 0 && relayed == cell_->relayed_by.end()) {
        assignment->set_relay(true);
        *assignment->mutable_relay_place_pose() = PoseAt(cell_->relay_x_m, cell_->relay_y_m, 0.04);
        cell_->relayed_by[id] = *arm_it;
      } else {
        *assignment->mutable_place_pose() = action.place_pose();
      }
      free_arms.erase(arm_it);
    }
    // Like the real coordinator: every arm of the cell is in the trajectory; an excluded arm is held still.
    for (const common::ArmState& state : request->arms()) {
      common::ArmTrajectory* trajectory = response->mutable_trajectory()->add_arms();
      trajectory->set_arm(state.name());
      const bool held = excluded.count(state.name()) != 0 && !cell_->coordinator_ignores_exclusions &&
                        !cell_->coordinator_moves_excluded_arms;
      for (int i = 0; i < 3; ++i) {
        common::JointTrajectoryPoint* point = trajectory->add_points();
        point->set_time_from_start_s(0.5 * i);
        for (int j = 0; j < 6; ++j) point->add_positions_rad(held ? 0.1 : 0.1 + 0.2 * i);
      }
    }
    response->mutable_trajectory()->set_duration_s(response->assignments_size() > 0 ? 1.0 : 0.0);
    response->set_rounds_lower_bound(1);
    // As the real coordinator: what is left if every final leg of this round succeeds.
    std::set<std::string> done_after(request->done_subtask_ids().begin(), request->done_subtask_ids().end());
    done_after.insert(request->failed_subtask_ids().begin(), request->failed_subtask_ids().end());
    for (const coordination::Assignment& assignment : response->assignments()) {
      if (!assignment.relay()) done_after.insert(assignment.subtask_id());
    }
    for (const common::Subtask& s : request->dag().subtasks()) {
      if (done_after.count(s.id()) == 0) response->add_next_grounding_candidate_ids(s.id());
    }
    cell_->plans.push_back(*response);
    return grpc::Status::OK;
  }

 private:
  ToyCell* cell_;
};

class TaskRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cell_.colors = {"red", "green", "blue", "yellow"};
    cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(200, 180, 160));
    cv::rectangle(frame, cv::Rect(100, 100, 80, 80), cv::Scalar(255, 87, 89), cv::FILLED);
    absl::StatusOr<EncodedImage> jpeg = EncodeColorImage(frame, ImageEncoding::kJpeg, 90);
    ASSERT_TRUE(jpeg.ok()) << jpeg.status();
    cell_.jpeg_frame = jpeg->data;
    // Blocks on the left and right of the table, their zones nearer the front.
    const double xs[] = {-0.25, 0.25, -0.15, 0.15};
    for (size_t i = 0; i < cell_.colors.size(); ++i) {
      const std::string& color = cell_.colors[i];
      cell_.objects.push_back({absl::StrCat("block_", color), common::OBJECT_CATEGORY_BLOCK, color, xs[i], 0.30});
      cell_.objects.push_back({absl::StrCat("zone_", color), common::OBJECT_CATEGORY_ZONE, color, xs[i], -0.20});
    }
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&arm_gateway_);
    builder.RegisterService(&grounding_);
    builder.RegisterService(&subtask_generator_);
    builder.RegisterService(&coordinator_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    auto channel = grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials());
    arm_stub_ = arm::ArmGatewayService::NewStub(channel);
    grounding_stub_ = grounding::GroundingService::NewStub(channel);
    subtask_stub_ = subtask::SubtaskService::NewStub(channel);
    coordinator_stub_ = coordination::CoordinationService::NewStub(channel);
    auto store = TaskStore::Open(":memory:");
    ASSERT_TRUE(store.ok());
    store_ = std::move(*store);
    events_ = std::make_unique<EventLog>(store_.get());
    cell_.evaluation.set_reward(1.0);
    // No retries at all: only an arm fault or a relay leg may still bring a subtask back.
    config_.default_max_retries_per_subtask = 0;
  }

  void TearDown() override { server_->Shutdown(); }

  // Runs one task to its end; returns its events.
  std::vector<v1::TaskEvent> Run(const v1::ExecuteTaskRequest& request, bool simulated, absl::Status* status) {
    auto created = store_->CreateTask(absl::StrCat("t", ++tasks_), request, absl::Now());
    EXPECT_TRUE(created.ok());
    Dependencies deps{arm_stub_.get(), grounding_stub_.get(), subtask_stub_.get(), coordinator_stub_.get(),
                      "arm_gateway", "grounding", "subtask_generator", "coordinator"};
    TaskRunner runner(deps, config_, events_.get(), store_.get(), created->task, simulated);
    *status = runner.Run();
    auto events = store_->ListEvents(created->task.task_id(), 0);
    EXPECT_TRUE(events.ok());
    return *events;
  }

  std::vector<v1::TaskEvent> RunInstruction(absl::Status* status) {
    v1::ExecuteTaskRequest request;
    request.set_instruction("put each block in the zone of its color");
    return Run(request, /*simulated=*/false, status);
  }

  ToyCell cell_;
  ToyArmGateway arm_gateway_{&cell_};
  ToyGrounding grounding_{&cell_};
  ToySubtaskGenerator subtask_generator_{&cell_};
  ToyCoordinator coordinator_{&cell_};
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<arm::ArmGatewayService::Stub> arm_stub_;
  std::unique_ptr<grounding::GroundingService::Stub> grounding_stub_;
  std::unique_ptr<subtask::SubtaskService::Stub> subtask_stub_;
  std::unique_ptr<coordination::CoordinationService::Stub> coordinator_stub_;
  std::unique_ptr<TaskStore> store_;
  std::unique_ptr<EventLog> events_;
  LoopConfig config_;
  int tasks_ = 0;
};

std::string Summary(const std::vector<v1::TaskEvent>& events) {
  std::string out;
  for (const v1::TaskEvent& event : events) {
    absl::StrAppend(&out, event.ShortDebugString().substr(0, 300), "\n");
  }
  return out;
}

const v1::TaskFinished& Finished(const std::vector<v1::TaskEvent>& events) {
  static const v1::TaskFinished kNone;
  return !events.empty() && events.back().has_finished() ? events.back().finished() : kNone;
}

TEST_F(TaskRunnerTest, AllFourSubtasksInTwoDualRoundsWithoutAFault) {
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(Finished(events).status_message(), "every subtask done (4 of 4)");
  EXPECT_EQ(Finished(events).metrics().rounds(), 2u);
  EXPECT_EQ(Finished(events).metrics().subtasks_done(), 4u);
  ASSERT_EQ(Finished(events).subtask_outcomes_size(), 4);
  for (const v1::SubtaskOutcome& outcome : Finished(events).subtask_outcomes()) {
    EXPECT_EQ(outcome.state(), v1::SUBTASK_STATE_DONE) << outcome.ShortDebugString();
    EXPECT_FALSE(outcome.arm().empty());
  }
  EXPECT_TRUE(events.front().has_accepted());
  // Every observation event carries a 320-pixel-wide JPEG thumbnail of the 640 x 480 frame.
  int observed = 0;
  for (const v1::TaskEvent& event : events) {
    if (!event.has_observation_captured()) continue;
    ++observed;
    const common::Image& thumbnail = event.observation_captured().thumbnail();
    EXPECT_EQ(thumbnail.width(), 320u);
    EXPECT_EQ(thumbnail.height(), 240u);
    EXPECT_EQ(thumbnail.encoding(), common::IMAGE_ENCODING_JPEG);
    EncodedImage encoded;
    encoded.encoding = ImageEncoding::kJpeg;
    encoded.width = 320;
    encoded.height = 240;
    encoded.data = thumbnail.data();
    absl::StatusOr<cv::Mat> decoded = DecodeColorImage(encoded);
    ASSERT_TRUE(decoded.ok()) << decoded.status();
    EXPECT_EQ(decoded->cols, 320);
    // The red square is still red (RGB order kept): 100..180 px in the frame is 50..90 in the thumbnail.
    const cv::Vec3b pixel = decoded->at<cv::Vec3b>(70, 70);
    EXPECT_GT(pixel[0], 200);
    EXPECT_LT(pixel[2], 140);
  }
  EXPECT_EQ(observed, 3) << "before the first round and after each of the two";

  // Each round carries the scene the planner saw and what each arm picks and places onto, for the gateway's
  // safety layer (loop.gateway_scene_check, on by default).
  absl::MutexLock lock(&cell_.mutex);
  ASSERT_EQ(cell_.round_requests.size(), 2u);
  for (const arm::ExecuteRoundRequest& request : cell_.round_requests) {
    std::set<std::string> ids;
    for (const auto& object : request.scene_objects()) ids.insert(object.id());
    EXPECT_FALSE(ids.empty()) << request.round_id();
    for (const common::ArmTrajectory& arm : request.trajectory().arms()) {
      if (arm.gripper_events().empty()) continue;
      EXPECT_EQ(ids.count(arm.pick_object_id()), 1u) << request.round_id() << " " << arm.arm();
      EXPECT_EQ(ids.count(arm.place_object_id()), 1u) << request.round_id() << " " << arm.arm();
    }
  }
}

// The outcome of each subtask, by id.
std::map<std::string, v1::SubtaskOutcome> Outcomes(const std::vector<v1::TaskEvent>& events) {
  std::map<std::string, v1::SubtaskOutcome> out;
  for (const v1::SubtaskOutcome& outcome : Finished(events).subtask_outcomes())
    out[outcome.subtask_id()] = outcome;
  return out;
}

// Issue 20: one subtask the grounder cannot find fails with its own reason; nobody else is charged with it.
TEST_F(TaskRunnerTest, AnUngroundableSubtaskFailsAloneWithItsOwnReasonAndTheRestIsDone) {
  cell_.ungroundable = {"green"};
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  const v1::TaskFinished& finished = Finished(events);
  EXPECT_EQ(finished.status(), v1::TASK_STATUS_PARTIAL) << Summary(events);
  EXPECT_THAT(finished.status_message(), HasSubstr("3 of 4 subtasks done, 1 failed"));
  EXPECT_THAT(finished.status_message(),
              HasSubstr("first cause: green (put the green block in the green zone) failed"));
  EXPECT_THAT(finished.status_message(), HasSubstr("toy: no green block in view"));
  EXPECT_EQ(finished.metrics().subtasks_done(), 3u);
  EXPECT_EQ(finished.metrics().subtasks_failed(), 1u);
  std::map<std::string, v1::SubtaskOutcome> outcomes = Outcomes(events);
  EXPECT_EQ(outcomes["green"].state(), v1::SUBTASK_STATE_FAILED);
  EXPECT_THAT(outcomes["green"].reason(), HasSubstr("toy: no green block in view"));
  for (const std::string id : {"red", "blue", "yellow"})
    EXPECT_EQ(outcomes[id].state(), v1::SUBTASK_STATE_DONE) << id;
  for (const v1::TaskEvent& event : events) {
    if (event.has_subtask_failed()) {
      EXPECT_EQ(event.subtask_failed().subtask_id(), "green");
    }
    EXPECT_FALSE(event.has_subtask_retried()) << event.ShortDebugString();
  }
  // The ungrounded subtask sat the round out; the coordinator was told so instead of being asked to plan it.
  absl::MutexLock lock(&cell_.mutex);
  ASSERT_FALSE(cell_.plan_requests.empty());
  EXPECT_THAT(std::vector<std::string>(cell_.plan_requests[0].deferred_subtask_ids().begin(),
                                       cell_.plan_requests[0].deferred_subtask_ids().end()),
              ::testing::ElementsAre("green"));
}

// Issue 20: a subtask no arm reaches fails with the coordinator's reason, what waits on it is blocked (naming
// it), and the rest of the task is done: PARTIAL, never "some subtasks could not be completed".
TEST_F(TaskRunnerTest, AnUnreachableSubtaskFailsWithItsReasonWhatWaitsOnItIsBlockedTheRestIsDone) {
  cell_.unplannable = {{"red", "ready subtask \"red\" is unreachable: toy: out of both arms' reach"}};
  cell_.predecessors = {{"blue", {"red"}}};
  config_.default_max_retries_per_subtask = 1;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  const v1::TaskFinished& finished = Finished(events);
  EXPECT_EQ(finished.status(), v1::TASK_STATUS_PARTIAL) << Summary(events);
  EXPECT_THAT(finished.status_message(),
              HasSubstr("2 of 4 subtasks done, 1 failed, 1 blocked behind a failed one; first cause: red"));
  EXPECT_THAT(finished.status_message(), HasSubstr("out of both arms' reach"));
  EXPECT_EQ(finished.metrics().subtasks_blocked(), 1u);
  EXPECT_EQ(finished.metrics().retries(), 1u) << "one retry of red, nothing else";
  std::map<std::string, v1::SubtaskOutcome> outcomes = Outcomes(events);
  EXPECT_EQ(outcomes["red"].state(), v1::SUBTASK_STATE_FAILED);
  EXPECT_EQ(outcomes["red"].attempts(), 2u);
  EXPECT_THAT(outcomes["red"].reason(), HasSubstr("coordinator: ready subtask \"red\" is unreachable"));
  EXPECT_EQ(outcomes["blue"].state(), v1::SUBTASK_STATE_BLOCKED);
  EXPECT_EQ(outcomes["blue"].reason(), "waits on red, which failed");
  EXPECT_EQ(outcomes["blue"].attempts(), 0u);
  EXPECT_EQ(outcomes["green"].state(), v1::SUBTASK_STATE_DONE);
  EXPECT_EQ(outcomes["yellow"].state(), v1::SUBTASK_STATE_DONE);
  for (const v1::TaskEvent& event : events) {
    if (event.has_subtask_retried()) {
      EXPECT_EQ(event.subtask_retried().subtask_id(), "red");
    }
    if (event.has_subtask_failed()) {
      EXPECT_EQ(event.subtask_failed().subtask_id(), "red");
    }
  }
  // The stored task carries the same outcomes.
  absl::StatusOr<v1::Task> stored = store_->GetTask(absl::StrCat("t", tasks_));
  ASSERT_TRUE(stored.ok()) << stored.status();
  EXPECT_EQ(stored->status(), v1::TASK_STATUS_PARTIAL);
  EXPECT_EQ(stored->subtask_outcomes_size(), 4);
}

// A PlanRound that fails as a whole naming one subtask (coordination.proto PlanRoundFailure) charges that
// subtask only: the others are neither retried nor failed, and are done in later rounds.
TEST_F(TaskRunnerTest, AWholeRoundPlanningFailureChargesOnlyTheSubtaskItNames) {
  cell_.plan_fails_naming = "red";
  config_.default_max_retries_per_subtask = 1;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  const v1::TaskFinished& finished = Finished(events);
  EXPECT_EQ(finished.status(), v1::TASK_STATUS_PARTIAL) << Summary(events);
  EXPECT_EQ(finished.metrics().retries(), 1u) << "one retry of red, nothing else";
  std::map<std::string, v1::SubtaskOutcome> outcomes = Outcomes(events);
  EXPECT_EQ(outcomes["red"].state(), v1::SUBTASK_STATE_FAILED);
  EXPECT_EQ(outcomes["red"].attempts(), 2u);
  EXPECT_THAT(outcomes["red"].reason(), HasSubstr("red cannot run together"));
  for (const std::string id : {"green", "blue", "yellow"}) {
    EXPECT_EQ(outcomes[id].state(), v1::SUBTASK_STATE_DONE) << id;
    EXPECT_EQ(outcomes[id].attempts(), 0u) << id << " was never charged";
  }
  for (const v1::TaskEvent& event : events) {
    if (event.has_subtask_retried()) {
      EXPECT_EQ(event.subtask_retried().subtask_id(), "red");
    }
    if (event.has_subtask_failed()) {
      EXPECT_EQ(event.subtask_failed().subtask_id(), "red");
    }
  }
}

// A failure that lasts for the rest of the task (a group in sequential mode, or with one arm left) fails the
// subtask it names at once: no retry that could not help, and the others are still done.
TEST_F(TaskRunnerTest, ALastingPlanningFailureFailsTheSubtaskItNamesWithoutRetrying) {
  cell_.plan_fails_naming = "red";
  cell_.plan_failure_lasts = true;
  config_.default_max_retries_per_subtask = 2;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  const v1::TaskFinished& finished = Finished(events);
  EXPECT_EQ(finished.status(), v1::TASK_STATUS_PARTIAL) << Summary(events);
  EXPECT_EQ(finished.metrics().retries(), 0u) << "a lasting failure is not retried";
  std::map<std::string, v1::SubtaskOutcome> outcomes = Outcomes(events);
  EXPECT_EQ(outcomes["red"].state(), v1::SUBTASK_STATE_FAILED);
  EXPECT_EQ(outcomes["red"].attempts(), 1u);
  EXPECT_THAT(outcomes["red"].reason(), HasSubstr("red cannot run together"));
  for (const std::string id : {"green", "blue", "yellow"}) {
    EXPECT_EQ(outcomes[id].state(), v1::SUBTASK_STATE_DONE) << id;
  }
  int planned_with_red = 0;
  {
    absl::MutexLock lock(&cell_.mutex);
    for (const coordination::PlanRoundRequest& request : cell_.plan_requests) {
      for (const coordination::ActionWithObjects& grounded : request.grounded_actions())
        planned_with_red += grounded.action().subtask_id() == "red";
    }
  }
  EXPECT_EQ(planned_with_red, 1) << "red was planned once";
}

TEST_F(TaskRunnerTest, NothingDoneIsFailedNamingTheFirstCause) {
  cell_.ungroundable = {"red", "green", "blue", "yellow"};
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  const v1::TaskFinished& finished = Finished(events);
  EXPECT_EQ(finished.status(), v1::TASK_STATUS_FAILED) << Summary(events);
  EXPECT_THAT(finished.status_message(), HasSubstr("0 of 4 subtasks done, 4 failed; first cause: "));
  EXPECT_THAT(finished.status_message(), HasSubstr("block in view"));
  for (const auto& [id, outcome] : Outcomes(events)) {
    EXPECT_EQ(outcome.state(), v1::SUBTASK_STATE_FAILED) << id;
    EXPECT_THAT(outcome.reason(), HasSubstr(absl::StrCat("no ", id, " block in view"))) << "its own reason";
  }
}

TEST_F(TaskRunnerTest, AFaultedArmIsDroppedAndTheTaskGoesOnWithTheOther) {
  cell_.fault_arm = "right";
  cell_.fault_after_rounds = 1;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status << Summary(events);
  const v1::TaskFinished& finished = Finished(events);
  EXPECT_EQ(finished.status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(finished.metrics().subtasks_done(), 4u);
  EXPECT_EQ(finished.metrics().subtasks_failed(), 0u);
  EXPECT_EQ(finished.metrics().retries(), 1u) << "the faulted arm's subtask is retried once";

  // The fault, the drop, the retry of the subtask it was doing, and only the left arm afterwards.
  int fault_at = -1;
  int dropped_at = -1;
  int retried_at = -1;
  std::string faulted_subtask;
  for (size_t i = 0; i < events.size(); ++i) {
    const v1::TaskEvent& event = events[i];
    if (event.has_round_executed() && fault_at < 0) {
      for (const v1::ArmRoundOutcome& outcome : event.round_executed().arms()) {
        if (outcome.outcome() != arm::ARM_OUTCOME_FAULTED) continue;
        EXPECT_EQ(outcome.arm(), "right");
        EXPECT_THAT(outcome.reason(), HasSubstr("injected fault"));
        EXPECT_EQ(event.round_executed().round(), 2u);
        fault_at = static_cast<int>(i);
        faulted_subtask = outcome.subtask_id();
      }
    }
    if (event.has_arm_dropped()) {
      EXPECT_EQ(dropped_at, -1) << "dropped twice";
      EXPECT_EQ(event.arm_dropped().arm(), "right");
      EXPECT_THAT(event.arm_dropped().reason(), HasSubstr("injected fault"));
      dropped_at = static_cast<int>(i);
    }
    if (event.has_subtask_retried()) {
      EXPECT_EQ(event.subtask_retried().subtask_id(), faulted_subtask);
      EXPECT_THAT(event.subtask_retried().reason(), HasSubstr("arm right faulted"));
      retried_at = static_cast<int>(i);
    }
    if (event.has_subtask_failed()) ADD_FAILURE() << "a subtask failed: " << event.ShortDebugString();
    if (fault_at >= 0 && event.has_round_planned()) {
      for (const coordination::Assignment& a : event.round_planned().assignments()) {
        EXPECT_NE(a.arm(), "right") << "round " << event.round_planned().round() << " assigns the faulted arm";
      }
    }
    if (fault_at >= 0 && event.has_subtask_done() && event.subtask_done().subtask_id() == faulted_subtask) {
      EXPECT_EQ(event.subtask_done().arm(), "left");
    }
  }
  ASSERT_GE(fault_at, 0) << Summary(events);
  EXPECT_GT(dropped_at, fault_at);
  EXPECT_GT(retried_at, dropped_at);
  EXPECT_FALSE(faulted_subtask.empty());
  EXPECT_EQ(finished.metrics().rounds(), 3u) << "two dual rounds, then the left arm alone";

  absl::MutexLock lock(&cell_.mutex);
  EXPECT_TRUE(cell_.faulted_arm_commanded.empty()) << "a faulted arm was commanded to move";
  // The third round's trajectory commands the left arm only: the held right arm is left out.
  ASSERT_EQ(cell_.commanded_arms.size(), 3u);
  EXPECT_THAT(cell_.commanded_arms[1], ::testing::ElementsAre("left", "right"));
  EXPECT_THAT(cell_.commanded_arms[2], ::testing::ElementsAre("left"));
  // Every PlanRound after the fault excluded the right arm.
  ASSERT_EQ(cell_.plan_requests.size(), 3u);
  EXPECT_TRUE(cell_.plan_requests[1].excluded_arms().empty());
  EXPECT_THAT(cell_.plan_requests[2].excluded_arms(), ::testing::ElementsAre("right"));
  // The retried subtask was grounded again, on the observation after the faulted round, from where the object
  // was dropped.
  const int64_t after_fault = 3;  // Captures: before round 1, after rounds 1, 2 and 3.
  EXPECT_EQ(cell_.groundings.count({after_fault, faulted_subtask}), 1u);
  bool planned_from_drop_point = false;
  for (const coordination::ActionWithObjects& grounded : cell_.plan_requests[2].grounded_actions()) {
    const common::GroundedAction& action = grounded.action();
    if (action.subtask_id() == faulted_subtask) planned_from_drop_point = action.pick_pose().position_m().y() < 0.1;
  }
  EXPECT_TRUE(planned_from_drop_point) << cell_.plan_requests[2].ShortDebugString();
}

TEST_F(TaskRunnerTest, AnArmReportedFaultedBeforeTheFirstRoundIsNeverPlanned) {
  {
    absl::MutexLock lock(&cell_.mutex);
    cell_.faulted_arms.insert("left");
  }
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(Finished(events).metrics().rounds(), 4u);
  int dropped = 0;
  for (const v1::TaskEvent& event : events) {
    dropped += event.has_arm_dropped() ? 1 : 0;
    if (event.has_round_planned()) {
      for (const auto& a : event.round_planned().assignments()) EXPECT_EQ(a.arm(), "right");
    }
  }
  EXPECT_EQ(dropped, 1);
}

TEST_F(TaskRunnerTest, APlanThatStillUsesADroppedArmIsRefusedAndTheArmDoesNotMove) {
  cell_.fault_arm = "left";  // The toy coordinator gives a lone action to the first arm listed: left.
  cell_.fault_after_rounds = 1;
  cell_.coordinator_ignores_exclusions = true;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  EXPECT_EQ(status.code(), absl::StatusCode::kInternal) << status;
  EXPECT_THAT(status.message(), HasSubstr("excluded arm left"));
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_FAILED);
  absl::MutexLock lock(&cell_.mutex);
  EXPECT_TRUE(cell_.faulted_arm_commanded.empty());
  EXPECT_GE(cell_.stops, 1) << "a failed task stops the arms";
}

TEST_F(TaskRunnerTest, ATrajectoryThatMovesADroppedArmIsRefused) {
  cell_.fault_arm = "right";
  cell_.fault_after_rounds = 1;
  cell_.coordinator_moves_excluded_arms = true;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  EXPECT_EQ(status.code(), absl::StatusCode::kInternal) << status;
  EXPECT_THAT(status.message(), HasSubstr("moves excluded arm right"));
  absl::MutexLock lock(&cell_.mutex);
  EXPECT_TRUE(cell_.faulted_arm_commanded.empty());
  EXPECT_EQ(cell_.commanded_arms.size(), 2u) << "no third round was sent";
}

TEST_F(TaskRunnerTest, ARelayLegLeavesItsSubtaskPendingAndTheOtherArmFinishesIt) {
  cell_.colors = {"red", "green"};
  cell_.objects.resize(4);
  cell_.relay_subtasks = {"red"};
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  const v1::TaskFinished& finished = Finished(events);
  EXPECT_EQ(finished.status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(finished.metrics().retries(), 0u) << "a relay leg is not a retry";
  EXPECT_EQ(finished.metrics().relay_legs(), 1u);
  EXPECT_EQ(finished.metrics().rounds(), 2u);

  int red_done = 0;
  bool relay_planned = false;
  for (const v1::TaskEvent& event : events) {
    if (event.has_round_planned() && event.round_planned().round() == 1) {
      for (const coordination::Assignment& a : event.round_planned().assignments()) {
        if (a.subtask_id() != "red") continue;
        EXPECT_TRUE(a.relay());
        EXPECT_EQ(a.arm(), "left");
        relay_planned = true;
      }
    }
    if (event.has_subtask_done() && event.subtask_done().subtask_id() == "red") {
      ++red_done;
      EXPECT_EQ(event.subtask_done().round(), 2u) << "not after the relay leg";
      EXPECT_EQ(event.subtask_done().arm(), "right") << "the final leg is the other arm's";
    }
    EXPECT_FALSE(event.has_subtask_retried()) << event.ShortDebugString();
  }
  EXPECT_TRUE(relay_planned) << Summary(events);
  EXPECT_EQ(red_done, 1);
  // The final leg was grounded on the new observation: it picks at the relay point.
  absl::MutexLock lock(&cell_.mutex);
  ASSERT_EQ(cell_.plan_requests.size(), 2u);
  ASSERT_EQ(cell_.plan_requests[1].grounded_actions_size(), 1);
  const common::GroundedAction& final_leg = cell_.plan_requests[1].grounded_actions(0).action();
  EXPECT_NEAR(final_leg.pick_pose().position_m().x(), cell_.relay_x_m, 1e-9);
  EXPECT_NEAR(final_leg.pick_pose().position_m().y(), cell_.relay_y_m, 1e-9);
  // With the grounder's ids of the picked object and its target.
  EXPECT_EQ(cell_.plan_requests[1].grounded_actions(0).pick_object_id(), "block_red");
  EXPECT_EQ(cell_.plan_requests[1].grounded_actions(0).place_object_id(), "zone_red");
  // The obstacles are the coordinator's to derive: the runner sends the scene, not boxes.
  EXPECT_EQ(cell_.plan_requests[1].obstacles_size(), 0);
  EXPECT_GT(cell_.plan_requests[1].scene_objects_size(), 0);
}

TEST_F(TaskRunnerTest, AMissedRelayPointIsAFailedAttempt) {
  cell_.colors = {"red"};
  cell_.objects.resize(2);
  cell_.relay_subtasks = {"red"};
  cell_.relay_miss_m = 0.10;
  config_.default_max_retries_per_subtask = 1;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  int retried = 0;
  for (const v1::TaskEvent& event : events) {
    if (event.has_subtask_done()) {
      EXPECT_GE(event.subtask_done().round(), 2u) << "done by its relay leg";
    }
    if (!event.has_subtask_retried()) continue;
    ++retried;
    EXPECT_THAT(event.subtask_retried().reason(), HasSubstr("relay point"));
  }
  EXPECT_EQ(retried, 1) << Summary(events);
  EXPECT_EQ(Finished(events).metrics().retries(), 1u);
}

TEST_F(TaskRunnerTest, GroundingStartedWithTheDescriptionIsReusedAndNeverRepeated) {
  cell_.fault_arm = "right";
  cell_.fault_after_rounds = 1;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  absl::MutexLock lock(&cell_.mutex);
  // No subtask is grounded twice on one observation, and every action planned was grounded on the observation
  // just before its round.
  for (const auto& entry : cell_.groundings) {
    EXPECT_EQ(cell_.groundings.count(entry), 1u) << "subtask " << entry.second << " at capture " << entry.first;
  }
  for (size_t round = 0; round < cell_.plan_requests.size(); ++round) {
    const int64_t capture = static_cast<int64_t>(round) + 1;  // One capture before each round here.
    for (const coordination::ActionWithObjects& grounded : cell_.plan_requests[round].grounded_actions()) {
      const common::GroundedAction& action = grounded.action();
      EXPECT_EQ(cell_.groundings.count({capture, action.subtask_id()}), 1u)
          << "round " << round + 1 << " subtask " << action.subtask_id();
    }
  }
}

TEST_F(TaskRunnerTest, GroundingNamesTheDescribedObservationInsteadOfSendingItAgain) {
  cell_.grounding_keeps_observations = true;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  absl::MutexLock lock(&cell_.mutex);
  EXPECT_EQ(cell_.ground_calls_with_frame, 0);
  EXPECT_GE(cell_.ground_calls_by_id, 4);
  // Grounded on the right frames: each planned action on the capture just before its round.
  for (size_t round = 0; round < cell_.plan_requests.size(); ++round) {
    for (const coordination::ActionWithObjects& grounded : cell_.plan_requests[round].grounded_actions()) {
      const common::GroundedAction& action = grounded.action();
      EXPECT_EQ(cell_.groundings.count({static_cast<int64_t>(round) + 1, action.subtask_id()}), 1u)
          << "round " << round + 1 << " subtask " << action.subtask_id();
    }
  }
}

TEST_F(TaskRunnerTest, AnObservationTheReplicaDoesNotHoldIsSentInFull) {
  cell_.grounding_keeps_observations = true;
  cell_.forgotten_observations = {1};  // The first round's frame: refused by id, then sent.
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(Finished(events).metrics().rounds(), 2u);
  absl::MutexLock lock(&cell_.mutex);
  EXPECT_GE(cell_.ground_calls_refused, 1);
  EXPECT_EQ(cell_.ground_calls_with_frame, cell_.ground_calls_refused) << "each refused call is sent once in full";
  EXPECT_GE(cell_.ground_calls_by_id, 1) << "later frames go by id again";
  for (const coordination::ActionWithObjects& grounded : cell_.plan_requests.front().grounded_actions()) {
    const common::GroundedAction& action = grounded.action();
    EXPECT_EQ(cell_.groundings.count({1, action.subtask_id()}), 1u) << action.subtask_id();
  }
}

// Issue 16 point 5: a simultaneity group's members are verified, retried and credited together.
TEST_F(TaskRunnerTest, AGroupIsCreditedOnlyTogetherAndRetriedTogether) {
  config_.default_max_retries_per_subtask = 1;
  cell_.groups = {{"red", "pair"}, {"green", "pair"}};
  cell_.miss_once = {"red"};
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(Finished(events).metrics().rounds(), 3u) << Summary(events);
  // Round 1 placed green but missed red: green was not credited, and both were done again in round 2.
  bool green_retried_for_its_partner = false;
  std::map<std::string, uint32_t> done_in_round;
  for (const v1::TaskEvent& event : events) {
    if (event.has_subtask_retried() && event.subtask_retried().subtask_id() == "green") {
      green_retried_for_its_partner =
          absl::StrContains(event.subtask_retried().reason(), "simultaneity group pair: partner red");
    }
    if (event.has_subtask_done())
      done_in_round[event.subtask_done().subtask_id()] = event.subtask_done().round();
  }
  EXPECT_TRUE(green_retried_for_its_partner) << Summary(events);
  EXPECT_EQ(done_in_round["red"], 2u);
  EXPECT_EQ(done_in_round["green"], 2u) << "credited with its partner, not in round 1";
  ASSERT_GE(cell_.plan_requests.size(), 2u);
  std::set<std::string> second_round;
  for (const coordination::Assignment& a : cell_.plans[1].assignments()) second_round.insert(a.subtask_id());
  EXPECT_EQ(second_round, (std::set<std::string>{"red", "green"})) << "the group went again as a whole";
  for (const v1::SubtaskOutcome& outcome : Finished(events).subtask_outcomes()) {
    EXPECT_EQ(outcome.state(), v1::SUBTASK_STATE_DONE) << outcome.ShortDebugString();
  }
}

// Outcomes are true (issue 16, roll-in-bowl-then-lid seed 1006): an object the camera no longer finds after
// its round is not "placed and then covered" merely because its target lies at the place (a bowl always
// does). Only an object of a later subtask that goes there hides it; here none does, so the subtask failed
// and the task is PARTIAL, not SUCCEEDED with every subtask done.
TEST_F(TaskRunnerTest, AnObjectLostFromViewOnItsBowlIsNotCreditedByTheBowlItself) {
  cell_.target_category = common::OBJECT_CATEGORY_BOWL;
  for (ToyObject& object : cell_.objects) {
    if (object.category == common::OBJECT_CATEGORY_ZONE) object.category = common::OBJECT_CATEGORY_BOWL;
  }
  cell_.unseen_once_placed = {"green"};
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_PARTIAL) << Summary(events);
  EXPECT_THAT(Finished(events).status_message(), HasSubstr("3 of 4 subtasks done, 1 failed"));
  const std::map<std::string, v1::SubtaskOutcome> outcomes = Outcomes(events);
  EXPECT_EQ(outcomes.at("green").state(), v1::SUBTASK_STATE_FAILED);
  EXPECT_THAT(outcomes.at("green").reason(), HasSubstr("object not at its target after the round"));
  for (const std::string color : {"red", "blue", "yellow"}) {
    EXPECT_EQ(outcomes.at(color).state(), v1::SUBTASK_STATE_DONE) << color;
  }
}

// The same lost object, retried: it is then a pending subtask whose object is gone, which asks for new
// subtasks; a generator that cannot plan the scene it now sees (seed 1006: "the scene has no roll") does not
// end the task FAILED. The plan goes on, the lost object's subtask fails on its own (grounding finds no
// green block) and the task is PARTIAL with what was really done.
TEST_F(TaskRunnerTest, AReplanTheGeneratorRefusesKeepsThePlanAndTheTaskEndsOnItsOutcomes) {
  config_.default_max_retries_per_subtask = 1;
  cell_.target_category = common::OBJECT_CATEGORY_BOWL;
  for (ToyObject& object : cell_.objects) {
    if (object.category == common::OBJECT_CATEGORY_ZONE) object.category = common::OBJECT_CATEGORY_BOWL;
  }
  cell_.unseen_once_placed = {"green"};
  cell_.replan_status =
      grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "toy: the scene has no green block");
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(cell_.generate_calls, 2) << "the lost block asked for new subtasks once";
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_PARTIAL) << Summary(events);
  const std::map<std::string, v1::SubtaskOutcome> outcomes = Outcomes(events);
  EXPECT_EQ(outcomes.at("green").state(), v1::SUBTASK_STATE_FAILED);
  EXPECT_THAT(outcomes.at("green").reason(), HasSubstr("object not seen"));
  for (const std::string color : {"red", "blue", "yellow"}) {
    EXPECT_EQ(outcomes.at(color).state(), v1::SUBTASK_STATE_DONE) << color;
  }
}

// Issue 17 point 5: a dependency blip is retried with backoff, and the task carries on.
TEST_F(TaskRunnerTest, ATransientGroundingOutageIsRetriedAndTheTaskSucceeds) {
  config_.retry_initial_backoff = absl::Milliseconds(5);
  cell_.outage_method = "GroundSubtask";
  cell_.outage_after_rounds = 1;
  cell_.outage_calls = 3;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(cell_.outage_failures, 3);
  EXPECT_EQ(Finished(events).metrics().dependency_retries(), 3u);
  EXPECT_EQ(Finished(events).metrics().retries(), 0u) << "no subtask is charged with the outage";
  EXPECT_EQ(Finished(events).metrics().subtasks_done(), 4u);
}

TEST_F(TaskRunnerTest, ATransientCoordinatorOutageIsRetriedAndTheTaskSucceeds) {
  config_.retry_initial_backoff = absl::Milliseconds(5);
  cell_.outage_method = "PlanRound";
  cell_.outage_calls = 2;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(Finished(events).metrics().dependency_retries(), 2u);
  EXPECT_EQ(Finished(events).metrics().rounds(), 2u);
}

// A lasting outage ends the task FAILED naming the dependency, with what was done before it recorded.
TEST_F(TaskRunnerTest, ALastingOutageFailsTheTaskNamingItAndKeepsWhatWasDone) {
  config_.retry_initial_backoff = absl::Milliseconds(5);
  config_.retry_max_backoff = absl::Milliseconds(20);
  config_.outage_limit = absl::Milliseconds(150);
  cell_.outage_method = "GroundSubtask";
  cell_.outage_after_rounds = 1;
  cell_.outage_calls = -1;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  EXPECT_TRUE(absl::IsUnavailable(status)) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_FAILED) << Summary(events);
  EXPECT_THAT(Finished(events).status_message(),
              HasSubstr("dependency grounding unavailable: toy: replica down"));
  EXPECT_THAT(Finished(events).status_message(), HasSubstr("(2 of 4 subtasks done)"));
  EXPECT_EQ(Finished(events).metrics().subtasks_done(), 2u);
  EXPECT_GT(Finished(events).metrics().dependency_retries(), 1u);
  EXPECT_GT(cell_.outage_failures, 2) << "retried before giving up";
  int done = 0;
  for (const v1::SubtaskOutcome& outcome : Finished(events).subtask_outcomes()) {
    done += outcome.state() == v1::SUBTASK_STATE_DONE;
    if (outcome.state() != v1::SUBTASK_STATE_DONE) {
      EXPECT_EQ(outcome.state(), v1::SUBTASK_STATE_PENDING) << outcome.ShortDebugString();
      EXPECT_THAT(outcome.reason(), HasSubstr("the task stopped (dependency grounding unavailable"));
    }
  }
  EXPECT_EQ(done, 2);
}

// ExecuteRound is never repeated: a round whose stream breaks is verified on the next observation.
TEST_F(TaskRunnerTest, ARoundWhoseResultIsLostIsCreditedWithWhatTheArmsDid) {
  cell_.lose_round_result_after = 0;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(Finished(events).metrics().rounds(), 2u) << "the lost round's two subtasks were found done";
  EXPECT_EQ(Finished(events).metrics().dependency_retries(), 1u);
  EXPECT_EQ(cell_.commanded_arms.size(), 2u) << "no round was sent twice";
  bool unknown_outcome_reported = false;
  for (const v1::TaskEvent& event : events) {
    if (!event.has_round_executed() || event.round_executed().round() != 1) continue;
    for (const v1::ArmRoundOutcome& arm : event.round_executed().arms()) {
      unknown_outcome_reported =
          unknown_outcome_reported || absl::StrContains(arm.reason(), "result was lost");
    }
  }
  EXPECT_TRUE(unknown_outcome_reported) << Summary(events);
}

TEST_F(TaskRunnerTest, ARoundCutOffBeforeMotionIsRetriedWithoutUsingUpRetries) {
  cell_.lose_round_result_after = 0;
  cell_.lost_round_moves = false;
  absl::Status status;
  const std::vector<v1::TaskEvent> events = RunInstruction(&status);  // No retries allowed (max 0).
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_EQ(Finished(events).metrics().rounds(), 3u);
  EXPECT_EQ(Finished(events).metrics().subtasks_failed(), 0u);
}

// Issue 17 point 10: a task deadline that runs out during a call is DEADLINE_EXCEEDED, not UNAVAILABLE.
TEST_F(TaskRunnerTest, ADeadlineThatRunsOutDuringACallIsDeadlineExceeded) {
  cell_.plan_delay = absl::Seconds(5);
  v1::ExecuteTaskRequest request;
  request.set_instruction("put each block in the zone of its color");
  request.mutable_options()->set_deadline_s(0.5);
  absl::Status status;
  const std::vector<v1::TaskEvent> events = Run(request, /*simulated=*/false, &status);
  EXPECT_TRUE(absl::IsDeadlineExceeded(status)) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_FAILED) << Summary(events);
  EXPECT_THAT(Finished(events).status_message(),
              HasSubstr("task deadline passed (0.5 s) while waiting for coordinator"));
}

// Issue 17 point 4: shutdown ends a task INTERRUPTED at once, even while a dependency stalls, and stops the
// arms.
TEST_F(TaskRunnerTest, InterruptEndsTheTaskInterruptedAtOnceDuringAStalledCall) {
  cell_.plan_delay = absl::Seconds(60);
  v1::ExecuteTaskRequest request;
  request.set_instruction("put each block in the zone of its color");
  auto created = store_->CreateTask("t-interrupted", request, absl::Now());
  ASSERT_TRUE(created.ok());
  Dependencies deps{arm_stub_.get(), grounding_stub_.get(), subtask_stub_.get(), coordinator_stub_.get(),
                    "arm_gateway",   "grounding",           "subtask_generator", "coordinator"};
  TaskRunner runner(deps, config_, events_.get(), store_.get(), created->task, /*simulated_cell=*/false);
  absl::Status status;
  std::thread thread([&] { status = runner.Run(); });
  for (int i = 0; i < 2000; ++i) {
    {
      absl::MutexLock lock(&cell_.mutex);
      if (cell_.plan_calls > 0) break;
    }
    absl::SleepFor(absl::Milliseconds(5));
  }
  const absl::Time interrupted = absl::Now();
  runner.Interrupt("orchestrator shutting down");
  thread.join();
  // Against a 60 s stall: the call in flight was cancelled, not waited out.
  EXPECT_LT(absl::Now() - interrupted, absl::Seconds(20));
  EXPECT_TRUE(absl::IsCancelled(status)) << status;
  auto events = store_->ListEvents("t-interrupted", 0);
  ASSERT_TRUE(events.ok());
  EXPECT_EQ(Finished(*events).status(), v1::TASK_STATUS_INTERRUPTED) << Summary(*events);
  EXPECT_THAT(Finished(*events).status_message(), HasSubstr("orchestrator shutting down"));
  auto stored = store_->GetTask("t-interrupted");
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->status(), v1::TASK_STATUS_INTERRUPTED);
  absl::MutexLock lock(&cell_.mutex);
  EXPECT_GE(cell_.stops, 1) << "the arms were told to stop";
}

// "Outcomes are true": on a simulated cell the camera's verification is not the last word. Every subtask
// verified on camera while the simulator's evaluation says a goal is not met (a kit piece in its hole but
// turned) ends PARTIAL naming that goal; with the evaluation agreeing, the same task is SUCCEEDED.
TEST_F(TaskRunnerTest, ASimulatedTaskTheCellsEvaluationDoesNotConfirmIsPartialNamingTheUnmetGoal) {
  v1::ExecuteTaskRequest request;
  request.mutable_sim_episode()->set_family("toy-family");
  request.mutable_sim_episode()->set_seed(7);
  absl::Status status;
  std::vector<v1::TaskEvent> events = Run(request, /*simulated=*/true, &status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  EXPECT_TRUE(Finished(events).metrics().reward_available());

  {
    absl::MutexLock lock(&cell_.mutex);
    cell_.evaluation.set_reward(0.75);
    arm::GoalResult* met = cell_.evaluation.add_goals();
    met->set_object_id("block_red");
    met->set_satisfied(true);
    arm::GoalResult* unmet = cell_.evaluation.add_goals();
    unmet->set_object_id("block_blue");
    unmet->set_satisfied(false);
    unmet->set_detail("yaw 41.0 deg off (> 15.0)");
  }
  events = Run(request, /*simulated=*/true, &status);
  ASSERT_TRUE(status.ok()) << status;
  const v1::TaskFinished& finished = Finished(events);
  EXPECT_EQ(finished.status(), v1::TASK_STATUS_PARTIAL) << Summary(events);
  EXPECT_THAT(finished.status_message(), HasSubstr("reward 0.750 (below 0.99)"));
  EXPECT_THAT(finished.status_message(), HasSubstr("block_blue: yaw 41.0 deg off (> 15.0)"));
  EXPECT_DOUBLE_EQ(finished.metrics().reward(), 0.75);
  // What the camera verified stays recorded per subtask.
  for (const v1::SubtaskOutcome& outcome : finished.subtask_outcomes())
    EXPECT_EQ(outcome.state(), v1::SUBTASK_STATE_DONE) << outcome.ShortDebugString();
}

// Outcomes are true on a hardware cell too (issue 20): there no simulator evaluates the end, and a kit piece
// in its hole but turned passes the position check (it sits at the hole's centre). The camera's yaw of the
// piece against the hole's, modulo the shape's symmetry, decides: 41 deg off fails, a quarter turn and 5 deg
// off is the same look for a square-symmetric shape and passes. Retried, the piece is placed right.
TEST_F(TaskRunnerTest, AKitPieceInItsHoleButTurnedIsNotDoneUntilItLiesTurnedLikeTheHole) {
  cell_.target_category = common::OBJECT_CATEGORY_KIT_HOLE;
  for (ToyObject& object : cell_.objects) {
    if (object.category == common::OBJECT_CATEGORY_ZONE) {
      object.category = common::OBJECT_CATEGORY_KIT_HOLE;
      object.yaw_rad = 0.3;
    }
    object.yaw_symmetry_rad = M_PI / 2;
  }
  const std::vector<ToyObject> start = cell_.objects;
  constexpr double kDeg = M_PI / 180.0;
  cell_.turned_once_rad = {{"green", 41.0 * kDeg}, {"blue", 95.0 * kDeg}};
  absl::Status status;
  std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_PARTIAL) << Summary(events);
  std::map<std::string, v1::SubtaskOutcome> outcomes = Outcomes(events);
  EXPECT_EQ(outcomes.at("green").state(), v1::SUBTASK_STATE_FAILED);
  EXPECT_THAT(outcomes.at("green").reason(),
              HasSubstr("object in zone_green but turned 41.0 deg from it (tolerance 15.0 deg)"));
  for (const std::string color : {"red", "blue", "yellow"}) {
    EXPECT_EQ(outcomes.at(color).state(), v1::SUBTASK_STATE_DONE) << color;
  }

  // With a retry, the turned piece is picked again and placed right.
  config_.default_max_retries_per_subtask = 1;
  cell_.objects = start;
  cell_.turned_once_rad = {{"green", 41.0 * kDeg}};
  events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  outcomes = Outcomes(events);
  EXPECT_EQ(outcomes.at("green").state(), v1::SUBTASK_STATE_DONE);
  // attempts counts the failed ones (as the other outcome tests read it): the turned placement.
  EXPECT_EQ(outcomes.at("green").attempts(), 1u) << outcomes.at("green").ShortDebugString();

  // Where perception does not know the piece's shape (symmetry 0), its yaw says nothing: position decides.
  config_.default_max_retries_per_subtask = 0;
  cell_.objects = start;
  for (ToyObject& object : cell_.objects) {
    if (object.category == common::OBJECT_CATEGORY_BLOCK) object.yaw_symmetry_rad = 0.0;
  }
  cell_.turned_once_rad = {{"green", 41.0 * kDeg}};
  events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
}

// Issue 15: the gateway's end effector goes with every GroundSubtask, so a gripper cell gets gripper grasps
// from its cell file alone; a gateway that reports none leaves the field unset (the grounder's default).
TEST_F(TaskRunnerTest, EveryGroundingCarriesTheEndEffectorTheGatewayReports) {
  common::EndEffector gripper;
  gripper.set_type(common::END_EFFECTOR_TYPE_PARALLEL_GRIPPER);
  gripper.set_stroke_m(0.07);
  gripper.set_finger_width_m(0.02);
  gripper.set_finger_thickness_m(0.008);
  gripper.set_grasp_depth_m(0.015);
  cell_.arm_end_effectors = {gripper, gripper};
  absl::Status status;
  std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  {
    absl::MutexLock lock(&cell_.mutex);
    ASSERT_GE(cell_.grounded_with.size(), 4u);
    for (const common::EndEffector& sent : cell_.grounded_with) {
      EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(sent, gripper))
          << sent.ShortDebugString();
    }
  }
}

TEST_F(TaskRunnerTest, AGatewayThatReportsNoEndEffectorLeavesItToTheGrounder) {
  absl::Status status;
  std::vector<v1::TaskEvent> events = RunInstruction(&status);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_SUCCEEDED) << Summary(events);
  absl::MutexLock lock(&cell_.mutex);
  ASSERT_GE(cell_.grounded_with.size(), 4u);
  for (const common::EndEffector& sent : cell_.grounded_with)
    EXPECT_EQ(sent.type(), common::END_EFFECTOR_TYPE_UNSPECIFIED);
}

TEST_F(TaskRunnerTest, ArmsWithDifferentEndEffectorsFailTheTaskBeforeAnyGrounding) {
  common::EndEffector suction;
  suction.set_type(common::END_EFFECTOR_TYPE_SUCTION);
  common::EndEffector gripper;
  gripper.set_type(common::END_EFFECTOR_TYPE_PARALLEL_GRIPPER);
  gripper.set_stroke_m(0.07);
  cell_.arm_end_effectors = {gripper, suction};
  absl::Status status;
  std::vector<v1::TaskEvent> events = RunInstruction(&status);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_FAILED) << Summary(events);
  EXPECT_THAT(Finished(events).status_message(), HasSubstr("end effectors differ"));
  EXPECT_THAT(Finished(events).status_message(), HasSubstr("right"));
  absl::MutexLock lock(&cell_.mutex);
  EXPECT_TRUE(cell_.grounded_with.empty());
}

class SetupFailureTest : public TaskRunnerTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(SetupFailureTest, TheTaskStreamsTaskAcceptedThenTaskFinishedFailed) {
  const std::string what = GetParam();
  if (what == "create_world") {
    cell_.create_world_status = grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, "too many worlds");
  } else if (what == "reset_world") {
    cell_.reset_world_status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "family: unknown");
  } else {
    cell_.first_capture_status = grpc::Status(grpc::StatusCode::INTERNAL, "camera not ready");
  }
  v1::ExecuteTaskRequest request;
  request.mutable_sim_episode()->set_family("toy-family");
  request.mutable_sim_episode()->set_seed(7);
  absl::Status status;
  const std::vector<v1::TaskEvent> events = Run(request, /*simulated=*/true, &status);
  EXPECT_FALSE(status.ok());
  ASSERT_GE(events.size(), 2u) << Summary(events);
  EXPECT_TRUE(events.front().has_accepted()) << Summary(events);
  EXPECT_EQ(events.front().accepted().request().sim_episode().family(), "toy-family");
  EXPECT_EQ(Finished(events).status(), v1::TASK_STATUS_FAILED) << Summary(events);
  EXPECT_THAT(Finished(events).status_message(),
              HasSubstr(what == "create_world" ? "too many worlds"
                                               : what == "reset_world" ? "family: unknown" : "camera not ready"));
  int accepted = 0;
  for (size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].sequence(), i + 1);
    accepted += events[i].has_accepted() ? 1 : 0;
  }
  EXPECT_EQ(accepted, 1);
  if (what == "reset_world" || what == "first_capture") {
    EXPECT_EQ(events.front().accepted().world_id(), "toy-world");
  }
}

INSTANTIATE_TEST_SUITE_P(Steps, SetupFailureTest, ::testing::Values("create_world", "reset_world", "first_capture"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace exs2d::orchestrator
