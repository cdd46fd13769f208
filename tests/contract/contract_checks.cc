#include "tests/contract/contract_checks.h"

#include <chrono>
#include <functional>
#include <map>
#include <set>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/descriptor_database.h>
#include <grpcpp/grpcpp.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "exs2d/arm/v1/arm_gateway.grpc.pb.h"
#include "exs2d/coordination/v1/coordination.grpc.pb.h"
#include "exs2d/grounding/v1/grounding.grpc.pb.h"
#include "exs2d/orchestrator/v1/orchestrator.grpc.pb.h"
#include "exs2d/subtask/v1/subtask_generator.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"

namespace exs2d::contract {
namespace {

using google::protobuf::DescriptorPool;
using google::protobuf::FileDescriptorProto;
using google::protobuf::MethodDescriptor;
using google::protobuf::ServiceDescriptor;
namespace reflection = grpc::reflection::v1alpha;

constexpr char kArm[] = "exs2d.arm.v1.ArmGatewayService";
constexpr char kGrounding[] = "exs2d.grounding.v1.GroundingService";
constexpr char kSubtask[] = "exs2d.subtask.v1.SubtaskService";
constexpr char kCoordination[] = "exs2d.coordination.v1.CoordinationService";
constexpr char kOrchestrator[] = "exs2d.orchestrator.v1.OrchestratorService";

// Shared state of one run.
struct Env {
  std::shared_ptr<grpc::Channel> channel;
  ContractOptions options;

  std::unique_ptr<grpc::ClientContext> Context(bool authenticated = true) const {
    auto context = std::make_unique<grpc::ClientContext>();
    context->set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(options.deadline_ms));
    if (authenticated && !options.bearer_token.empty()) {
      context->AddMetadata("authorization", absl::StrCat("Bearer ", options.bearer_token));
    }
    return context;
  }
};

using Check = std::function<CheckResult(const Env&)>;

CheckResult Pass(std::string name, std::string detail = "") { return {std::move(name), true, std::move(detail)}; }
CheckResult Fail(std::string name, std::string detail) { return {std::move(name), false, std::move(detail)}; }

std::string Describe(const grpc::Status& status) {
  return absl::StrCat("code ", status.error_code(), " (", status.error_message(), ")");
}

// A call must fail with `code` and, when given, name `field` in its message.
CheckResult ExpectCode(const std::string& name, const grpc::Status& status, grpc::StatusCode code,
                       const std::string& field = "") {
  if (status.error_code() != code) {
    return Fail(name, absl::StrCat("expected code ", code, ", got ", Describe(status)));
  }
  if (!field.empty() && status.error_message().find(field) == std::string::npos) {
    return Fail(name, absl::StrCat("error message does not name '", field, "': ", status.error_message()));
  }
  return Pass(name, status.error_message());
}

CheckResult CheckHealth(const Env& env) {
  auto stub = grpc::health::v1::Health::NewStub(env.channel);
  for (const std::string& service : {std::string(), env.options.service}) {
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    grpc::health::v1::HealthCheckResponse response;
    auto context = env.Context(/*authenticated=*/false);
    grpc::Status status = stub->Check(context.get(), request, &response);
    if (!status.ok()) return Fail("health", absl::StrCat("Check(\"", service, "\"): ", Describe(status)));
    if (response.status() != grpc::health::v1::HealthCheckResponse::SERVING) {
      return Fail("health", absl::StrCat("Check(\"", service, "\") is ",
                                         grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status())));
    }
  }
  return Pass("health", "SERVING");
}

CheckResult CheckReflection(const Env& env) {
  auto stub = reflection::ServerReflection::NewStub(env.channel);
  auto context = env.Context(/*authenticated=*/false);
  auto stream = stub->ServerReflectionInfo(context.get());
  reflection::ServerReflectionRequest list;
  list.set_list_services("*");
  reflection::ServerReflectionResponse listed;
  if (!stream->Write(list) || !stream->Read(&listed)) {
    return Fail("reflection", absl::StrCat("list_services failed: ", Describe(stream->Finish())));
  }
  std::set<std::string> names;
  for (const auto& service : listed.list_services_response().service()) names.insert(service.name());
  if (names.count(env.options.service) == 0) {
    return Fail("reflection", absl::StrCat(env.options.service, " not listed; server lists ",
                                           absl::StrJoin(names, ", ")));
  }
  reflection::ServerReflectionRequest symbol;
  symbol.set_file_containing_symbol(env.options.service);
  reflection::ServerReflectionResponse files;
  if (!stream->Write(symbol) || !stream->Read(&files) || !files.has_file_descriptor_response()) {
    return Fail("reflection", "file_containing_symbol returned no descriptors");
  }
  stream->WritesDone();
  stream->Finish();

  google::protobuf::SimpleDescriptorDatabase database;
  for (const std::string& bytes : files.file_descriptor_response().file_descriptor_proto()) {
    FileDescriptorProto file;
    if (!file.ParseFromString(bytes)) return Fail("reflection", "a file descriptor does not parse");
    database.Add(file);
  }
  // Dependencies the server did not send (well-known types) come from the compiled pool.
  google::protobuf::DescriptorPoolDatabase compiled(*DescriptorPool::generated_pool());
  google::protobuf::MergedDescriptorDatabase merged(&database, &compiled);
  DescriptorPool served_pool(&merged);
  const ServiceDescriptor* served = served_pool.FindServiceByName(env.options.service);
  const ServiceDescriptor* expected = DescriptorPool::generated_pool()->FindServiceByName(env.options.service);
  if (served == nullptr) return Fail("reflection", "served descriptors do not define the service");
  if (expected == nullptr) return Fail("reflection", "this checker was built without that service's contract");
  std::vector<std::string> problems;
  for (int i = 0; i < expected->method_count(); ++i) {
    const MethodDescriptor* want = expected->method(i);
    const MethodDescriptor* got = served->FindMethodByName(want->name());
    if (got == nullptr) {
      problems.push_back(absl::StrCat("missing method ", want->name()));
      continue;
    }
    if (got->input_type()->full_name() != want->input_type()->full_name() ||
        got->output_type()->full_name() != want->output_type()->full_name() ||
        got->client_streaming() != want->client_streaming() || got->server_streaming() != want->server_streaming()) {
      problems.push_back(absl::StrCat("method ", want->name(), " has a different signature"));
    }
  }
  if (served->method_count() != expected->method_count()) {
    problems.push_back(absl::StrCat("serves ", served->method_count(), " methods, contract has ",
                                    expected->method_count()));
  }
  if (!problems.empty()) return Fail("reflection", absl::StrJoin(problems, "; "));
  return Pass("reflection", absl::StrCat(expected->method_count(), " methods match the contract"));
}

// ---- Arm gateway ------------------------------------------------------------------------------------------

std::vector<Check> ArmChecks() {
  using namespace exs2d::arm::v1;  // NOLINT: local to the checks.
  return {
      [](const Env& env) {
        auto stub = ArmGatewayService::NewStub(env.channel);
        ListArmsResponse response;
        grpc::Status status = stub->ListArms(env.Context().get(), ListArmsRequest(), &response);
        if (!status.ok()) return Fail("arm.list_arms", Describe(status));
        if (response.arms_size() == 0) return Fail("arm.list_arms", "no arms");
        for (const auto& arm : response.arms()) {
          if (arm.name().empty() || arm.joint_positions_rad_size() == 0 ||
              arm.joint_names_size() != arm.joint_positions_rad_size()) {
            return Fail("arm.list_arms", absl::StrCat("arm '", arm.name(), "' lacks names or joints"));
          }
        }
        return Pass("arm.list_arms", absl::StrCat(response.arms_size(), " arms"));
      },
      [](const Env& env) {
        auto stub = ArmGatewayService::NewStub(env.channel);
        GetArmStateRequest request;
        request.set_arm("no-such-arm");
        GetArmStateResponse response;
        return ExpectCode("arm.unknown_arm_is_not_found", stub->GetArmState(env.Context().get(), request, &response),
                          grpc::StatusCode::NOT_FOUND);
      },
      [](const Env& env) {
        auto stub = ArmGatewayService::NewStub(env.channel);
        GetCellModelResponse cell;
        grpc::Status status = stub->GetCellModel(env.Context().get(), GetCellModelRequest(), &cell);
        if (!status.ok()) return Fail("arm.cell_model", Describe(status));
        const auto& w = cell.workspace();
        if (!(w.x_min_m() < w.x_max_m() && w.y_min_m() < w.y_max_m()) || cell.arms_size() == 0 ||
            cell.camera_intrinsics().width() == 0) {
          return Fail("arm.cell_model", "workspace, arms or camera missing");
        }
        return Pass("arm.cell_model", cell.backend());
      },
      [](const Env& env) {
        auto stub = ArmGatewayService::NewStub(env.channel);
        CaptureResponse response;
        grpc::Status status = stub->Capture(env.Context().get(), CaptureRequest(), &response);
        if (status.error_code() == grpc::StatusCode::UNIMPLEMENTED) {
          return Pass("arm.capture", "backend has no camera (UNIMPLEMENTED)");
        }
        if (!status.ok()) return Fail("arm.capture", Describe(status));
        const auto& o = response.observation();
        if (o.color().width() != o.intrinsics().width() || o.depth().height() != o.intrinsics().height() ||
            o.color().data().empty() || o.depth().data().empty()) {
          return Fail("arm.capture", "observation images do not match its intrinsics");
        }
        return Pass("arm.capture", absl::StrCat(o.color().width(), "x", o.color().height()));
      },
      [](const Env& env) {
        // A trajectory for an arm the cell does not have is refused before anything moves, with the code
        // every RPC gives an unknown arm (issue 17 point 10: it was INVALID_ARGUMENT here, NOT_FOUND in
        // GetArmState).
        auto stub = ArmGatewayService::NewStub(env.channel);
        ExecuteRoundRequest request;
        request.set_round_id("contract-check");
        auto* arm = request.mutable_trajectory()->add_arms();
        arm->set_arm("no-such-arm");
        arm->add_points()->add_positions_rad(0.0);
        auto context = env.Context();
        auto reader = stub->ExecuteRound(context.get(), request);
        ExecuteRoundResponse event;
        while (reader->Read(&event)) {
        }
        return ExpectCode("arm.trajectory_for_unknown_arm_is_not_found", reader->Finish(),
                          grpc::StatusCode::NOT_FOUND, "trajectory.arms[0].arm");
      },
      [](const Env& env) {
        auto stub = ArmGatewayService::NewStub(env.channel);
        ResetFaultRequest request;
        request.set_arm("no-such-arm");
        ResetFaultResponse response;
        return ExpectCode("arm.reset_fault_unknown_arm_is_not_found",
                          stub->ResetFault(env.Context().get(), request, &response),
                          grpc::StatusCode::NOT_FOUND, "no-such-arm");
      },
      [](const Env& env) {
        // A malformed trajectory for an arm the cell has stays INVALID_ARGUMENT naming the field: joint names
        // that are not the arm's (and one position for a 6-joint arm). Refused while converting the request,
        // before any arm state is read, so an e-stopped cell answers the same; nothing can move.
        auto stub = ArmGatewayService::NewStub(env.channel);
        ListArmsResponse arms;
        grpc::Status listed = stub->ListArms(env.Context().get(), ListArmsRequest(), &arms);
        if (!listed.ok() || arms.arms_size() == 0) {
          return Fail("arm.bad_trajectory_is_invalid_argument",
                      absl::StrCat("no arm to address: ", Describe(listed)));
        }
        ExecuteRoundRequest request;
        request.set_round_id("contract-check");
        auto* arm = request.mutable_trajectory()->add_arms();
        arm->set_arm(arms.arms(0).name());
        arm->add_joint_names("no-such-joint");
        arm->add_points()->add_positions_rad(0.0);
        auto context = env.Context();
        auto reader = stub->ExecuteRound(context.get(), request);
        ExecuteRoundResponse event;
        while (reader->Read(&event)) {
        }
        return ExpectCode("arm.bad_trajectory_is_invalid_argument", reader->Finish(),
                          grpc::StatusCode::INVALID_ARGUMENT, "trajectory.arms[0]");
      },
      [](const Env& env) {
        auto stub = ArmGatewayService::NewStub(env.channel);
        ResetWorldRequest request;  // No family.
        ResetWorldResponse response;
        grpc::Status status = stub->ResetWorld(env.Context().get(), request, &response);
        if (status.error_code() == grpc::StatusCode::FAILED_PRECONDITION) {
          return Pass("arm.reset_world_validates", "hardware cell: no worlds");
        }
        return ExpectCode("arm.reset_world_validates", status, grpc::StatusCode::INVALID_ARGUMENT, "family");
      },
  };
}

// ---- Grounding ---------------------------------------------------------------------------------------------

std::vector<Check> GroundingChecks() {
  using namespace exs2d::grounding::v1;  // NOLINT
  return {
      [](const Env& env) {
        auto stub = GroundingService::NewStub(env.channel);
        DescribeSceneRequest request;  // No observation.
        DescribeSceneResponse response;
        return ExpectCode("grounding.empty_observation_is_invalid_argument",
                          stub->DescribeScene(env.Context().get(), request, &response),
                          grpc::StatusCode::INVALID_ARGUMENT, "observation");
      },
      [](const Env& env) {
        auto stub = GroundingService::NewStub(env.channel);
        GroundSubtaskRequest request;
        GroundSubtaskResponse response;
        return ExpectCode("grounding.ground_without_observation_is_invalid_argument",
                          stub->GroundSubtask(env.Context().get(), request, &response),
                          grpc::StatusCode::INVALID_ARGUMENT, "observation");
      },
  };
}

// ---- Subtask generator --------------------------------------------------------------------------------------

std::vector<Check> SubtaskChecks() {
  using namespace exs2d::subtask::v1;  // NOLINT
  return {
      [](const Env& env) {
        auto stub = SubtaskService::NewStub(env.channel);
        GenerateSubtasksRequest request;  // No instruction.
        GenerateSubtasksResponse response;
        return ExpectCode("subtask.empty_instruction_is_invalid_argument",
                          stub->GenerateSubtasks(env.Context().get(), request, &response),
                          grpc::StatusCode::INVALID_ARGUMENT, "instruction");
      },
      [](const Env& env) {
        auto stub = SubtaskService::NewStub(env.channel);
        GenerateSubtasksRequest request;
        request.set_instruction("put the blocks in the bowls with matching colors");
        for (const char* color : {"red", "blue"}) {
          auto* block = request.mutable_scene()->add_objects();
          block->set_id(absl::StrCat("block_", color));
          block->set_category(exs2d::common::v1::OBJECT_CATEGORY_BLOCK);
          block->set_color(color);
          auto* bowl = request.mutable_scene()->add_objects();
          bowl->set_id(absl::StrCat("bowl_", color));
          bowl->set_category(exs2d::common::v1::OBJECT_CATEGORY_BOWL);
          bowl->set_color(color);
        }
        GenerateSubtasksResponse response;
        grpc::Status status = stub->GenerateSubtasks(env.Context().get(), request, &response);
        if (!status.ok()) return Fail("subtask.generates_a_plan", Describe(status));
        if (response.dag().subtasks_size() != 2) {
          return Fail("subtask.generates_a_plan",
                      absl::StrCat("expected 2 subtasks, got ", response.dag().subtasks_size()));
        }
        return Pass("subtask.generates_a_plan", response.backend());
      },
  };
}

// ---- Coordinator --------------------------------------------------------------------------------------------

std::vector<Check> CoordinationChecks() {
  using namespace exs2d::coordination::v1;  // NOLINT
  return {
      [](const Env& env) {
        auto stub = CoordinationService::NewStub(env.channel);
        ComputeLevelsRequest request;
        auto* a = request.mutable_dag()->add_subtasks();
        a->set_id("a");
        a->add_predecessors("b");
        auto* b = request.mutable_dag()->add_subtasks();
        b->set_id("b");
        b->add_predecessors("a");
        ComputeLevelsResponse response;
        return ExpectCode("coordination.cycle_is_invalid_argument",
                          stub->ComputeLevels(env.Context().get(), request, &response),
                          grpc::StatusCode::INVALID_ARGUMENT, "cycle");
      },
      [](const Env& env) {
        auto stub = CoordinationService::NewStub(env.channel);
        ComputeLevelsRequest request;
        for (int i = 0; i < 3; ++i) {
          auto* s = request.mutable_dag()->add_subtasks();
          s->set_id(absl::StrCat("s", i));
          if (i > 0) s->add_predecessors(absl::StrCat("s", i - 1));
        }
        request.add_done_subtask_ids("s0");
        ComputeLevelsResponse response;
        grpc::Status status = stub->ComputeLevels(env.Context().get(), request, &response);
        if (!status.ok()) return Fail("coordination.levels_of_a_chain", Describe(status));
        if (response.levels_size() != 3 || response.ready_subtask_ids_size() != 1 ||
            response.ready_subtask_ids(0) != "s1") {
          return Fail("coordination.levels_of_a_chain", response.ShortDebugString());
        }
        return Pass("coordination.levels_of_a_chain");
      },
  };
}

// ---- Orchestrator -------------------------------------------------------------------------------------------

std::vector<Check> OrchestratorChecks() {
  using namespace exs2d::orchestrator::v1;  // NOLINT
  return {
      [](const Env& env) {
        auto stub = OrchestratorService::NewStub(env.channel);
        ExecuteTaskRequest request;  // Neither instruction nor episode.
        auto context = env.Context();
        auto reader = stub->ExecuteTask(context.get(), request);
        ExecuteTaskResponse event;
        while (reader->Read(&event)) {
        }
        return ExpectCode("orchestrator.empty_request_is_invalid_argument", reader->Finish(),
                          grpc::StatusCode::INVALID_ARGUMENT, "instruction");
      },
      [](const Env& env) {
        auto stub = OrchestratorService::NewStub(env.channel);
        GetTaskRequest request;
        request.set_task_id("no-such-task");
        GetTaskResponse response;
        return ExpectCode("orchestrator.unknown_task_is_not_found",
                          stub->GetTask(env.Context().get(), request, &response), grpc::StatusCode::NOT_FOUND);
      },
      [](const Env& env) {
        auto stub = OrchestratorService::NewStub(env.channel);
        ListTasksRequest request;
        request.set_page_token("not-a-token!");
        ListTasksResponse response;
        return ExpectCode("orchestrator.bad_page_token_is_invalid_argument",
                          stub->ListTasks(env.Context().get(), request, &response),
                          grpc::StatusCode::INVALID_ARGUMENT, "page_token");
      },
  };
}

const std::map<std::string, std::function<std::vector<Check>()>>& Registry() {
  static const auto* registry = new std::map<std::string, std::function<std::vector<Check>()>>{
      {kArm, ArmChecks},
      {kGrounding, GroundingChecks},
      {kSubtask, SubtaskChecks},
      {kCoordination, CoordinationChecks},
      {kOrchestrator, OrchestratorChecks},
  };
  return *registry;
}

}  // namespace

std::vector<std::string> KnownServices() {
  std::vector<std::string> names;
  for (const auto& [name, checks] : Registry()) names.push_back(name);
  return names;
}

std::vector<CheckResult> RunContractChecks(const std::shared_ptr<grpc::Channel>& channel,
                                           const ContractOptions& options) {
  Env env{channel, options};
  std::vector<CheckResult> results = {CheckHealth(env), CheckReflection(env)};
  auto it = Registry().find(options.service);
  if (it == Registry().end()) {
    results.push_back(Fail("service", absl::StrCat("unknown service ", options.service)));
    return results;
  }
  for (const Check& check : it->second()) results.push_back(check(env));
  return results;
}

}  // namespace exs2d::contract
