// The orchestrator's API behaviour that does not need a working cell: validation, idempotency, event replay,
// listing, and a dependency that is down (the arm gateway address has no server behind it).
#include "services/orchestrator/orchestrator_service.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <grpcpp/grpcpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "common/server/server_runner.h"

namespace exs2d::orchestrator {
namespace {

using ::testing::HasSubstr;

// A loopback address nothing listens on: bind a socket's port and close it.
std::string DeadAddress() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
  socklen_t length = sizeof(address);
  getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  close(fd);
  return absl::StrCat("127.0.0.1:", ntohs(address.sin_port));
}

class OrchestratorServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto store = TaskStore::Open(":memory:");
    ASSERT_TRUE(store.ok());
    store_ = std::move(*store);
    events_ = std::make_unique<EventLog>(store_.get());
    dead_ = grpc::CreateChannel(DeadAddress(), grpc::InsecureChannelCredentials());
    arm_ = exs2d::arm::v1::ArmGatewayService::NewStub(dead_);
    grounding_ = exs2d::grounding::v1::GroundingService::NewStub(dead_);
    subtask_ = exs2d::subtask::v1::SubtaskService::NewStub(dead_);
    coordinator_ = exs2d::coordination::v1::CoordinationService::NewStub(dead_);
    CellDependencies cell;
    cell.cell_id = "lab";
    cell.simulated = false;
    cell.services = {arm_.get(), grounding_.get(), subtask_.get(), coordinator_.get(), "arm_gateway (dead)",
                     "grounding", "subtask_generator", "coordinator"};
    TaskManagerOptions options;
    options.loop.capture_timeout = absl::Seconds(2);
    // Every dependency here is dead for good: retried for 0.3 s (20 s as shipped), then the task fails; so is
    // the Stop of the arms (6 s as shipped).
    options.loop.outage_limit = absl::Milliseconds(300);
    options.loop.stop_timeout = absl::Milliseconds(300);
    manager_ = std::make_unique<TaskManager>(std::vector<CellDependencies>{cell}, options, store_.get(), events_.get());
    int n = 0;
    service_ = std::make_unique<OrchestratorServiceImpl>(store_.get(), events_.get(), manager_.get(),
                                                         [n]() mutable { return absl::StrCat("t", ++n); });
    // The server every service runs (ServerRunner): requests pass the project's request validator first.
    ServerConfig config;
    config.host = "127.0.0.1";
    config.port = 0;
    auto runner = ServerRunner::Create(config, {BindService<v1::OrchestratorService>(service_.get())});
    ASSERT_TRUE(runner.ok()) << runner.status();
    server_ = *std::move(runner);
    stub_ = v1::OrchestratorService::NewStub(
        grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials()));
  }

  void TearDown() override {
    server_->Shutdown(absl::ZeroDuration());
    manager_.reset();
  }

  // Runs ExecuteTask to its end; returns the final status and the events.
  grpc::Status Execute(const v1::ExecuteTaskRequest& request, std::vector<v1::TaskEvent>* events) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    auto reader = stub_->ExecuteTask(&context, request);
    v1::ExecuteTaskResponse response;
    while (reader->Read(&response)) events->push_back(response.event());
    return reader->Finish();
  }

  std::unique_ptr<TaskStore> store_;
  std::unique_ptr<EventLog> events_;
  std::shared_ptr<grpc::Channel> dead_;
  std::unique_ptr<exs2d::arm::v1::ArmGatewayService::Stub> arm_;
  std::unique_ptr<exs2d::grounding::v1::GroundingService::Stub> grounding_;
  std::unique_ptr<exs2d::subtask::v1::SubtaskService::Stub> subtask_;
  std::unique_ptr<exs2d::coordination::v1::CoordinationService::Stub> coordinator_;
  std::unique_ptr<TaskManager> manager_;
  std::unique_ptr<OrchestratorServiceImpl> service_;
  std::unique_ptr<ServerRunner> server_;
  std::unique_ptr<v1::OrchestratorService::Stub> stub_;
};

TEST_F(OrchestratorServiceTest, DependencyDownIsUnavailableNamingItAndIsRecorded) {
  v1::ExecuteTaskRequest request;
  request.set_instruction("put the blocks in the bowls with matching colors");
  request.set_client_request_id("req-1");
  std::vector<v1::TaskEvent> events;
  grpc::Status status = Execute(request, &events);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_THAT(status.error_message(), HasSubstr("arm_gateway (dead)"));
  ASSERT_FALSE(events.empty());
  EXPECT_TRUE(events.back().has_finished());
  EXPECT_EQ(events.back().finished().status(), v1::TASK_STATUS_FAILED);
  for (size_t i = 0; i < events.size(); ++i) EXPECT_EQ(events[i].sequence(), i + 1);

  auto stored = store_->GetTask("t1");
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->status(), v1::TASK_STATUS_FAILED);
  EXPECT_THAT(stored->status_message(), HasSubstr("unavailable"));
}

TEST_F(OrchestratorServiceTest, SameClientRequestIdReplaysTheSameTaskInsteadOfStartingAnother) {
  v1::ExecuteTaskRequest request;
  request.set_instruction("stack all the blocks on the green zone");
  request.set_client_request_id("req-7");
  std::vector<v1::TaskEvent> first, second;
  Execute(request, &first);
  Execute(request, &second);
  ASSERT_FALSE(second.empty());
  EXPECT_EQ(second.front().task_id(), first.front().task_id());
  EXPECT_EQ(second.size(), first.size());
  grpc::ClientContext context;
  v1::ListTasksResponse listed;
  ASSERT_TRUE(stub_->ListTasks(&context, v1::ListTasksRequest(), &listed).ok());
  EXPECT_EQ(listed.tasks_size(), 1);
}

TEST_F(OrchestratorServiceTest, WatchTaskResumesAfterASequenceNumber) {
  v1::ExecuteTaskRequest request;
  request.set_instruction("assemble the kit");
  std::vector<v1::TaskEvent> events;
  Execute(request, &events);
  ASSERT_GE(events.size(), 1u);
  grpc::ClientContext context;
  v1::WatchTaskRequest watch;
  watch.set_task_id(events.front().task_id());
  watch.set_after_sequence(events.size() - 1);
  auto reader = stub_->WatchTask(&context, watch);
  v1::WatchTaskResponse response;
  std::vector<v1::TaskEvent> replayed;
  while (reader->Read(&response)) replayed.push_back(response.event());
  EXPECT_TRUE(reader->Finish().ok());
  ASSERT_EQ(replayed.size(), 1u);
  EXPECT_EQ(replayed[0].sequence(), events.size());
  EXPECT_TRUE(replayed[0].has_finished());
}

TEST_F(OrchestratorServiceTest, BadRequestsAreInvalidArgumentNamingTheField) {
  std::vector<v1::TaskEvent> events;
  v1::ExecuteTaskRequest empty;
  grpc::Status status = Execute(empty, &events);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("instruction"));
  EXPECT_TRUE(events.empty());

  v1::ExecuteTaskRequest episode_on_hardware;
  episode_on_hardware.mutable_sim_episode()->set_family("blocks-in-bowls");
  status = Execute(episode_on_hardware, &events);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("sim_episode"));

  v1::ExecuteTaskRequest bad_options;
  bad_options.set_instruction("x");
  bad_options.mutable_options()->set_deadline_s(-1);
  EXPECT_THAT(Execute(bad_options, &events).error_message(), HasSubstr("options.deadline_s"));

  v1::ExecuteTaskRequest unknown_cell;
  unknown_cell.set_instruction("x");
  unknown_cell.set_cell_id("mars");
  EXPECT_THAT(Execute(unknown_cell, &events).error_message(), HasSubstr("cell_id"));

  grpc::ClientContext context;
  v1::GetTaskResponse got;
  v1::GetTaskRequest get;
  get.set_task_id("nope");
  EXPECT_EQ(stub_->GetTask(&context, get, &got).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(store_->ListTasks(10, "", v1::TASK_STATUS_UNSPECIFIED)->tasks.empty()) << "bad input loses nothing, records nothing";
}

TEST_F(OrchestratorServiceTest, CancellingAFinishedTaskIsFailedPrecondition) {
  v1::ExecuteTaskRequest request;
  request.set_instruction("assemble the kit");
  std::vector<v1::TaskEvent> events;
  Execute(request, &events);
  grpc::ClientContext context;
  v1::CancelTaskRequest cancel;
  cancel.set_task_id(events.front().task_id());
  v1::CancelTaskResponse response;
  EXPECT_EQ(stub_->CancelTask(&context, cancel, &response).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
}

// Issue 17: two tasks with a 6 MB sim_episode.family and one with a 6 MB unknown field were accepted and
// stored, and ListTasks failed for everyone from then on. Now they are refused before anything is stored.
TEST_F(OrchestratorServiceTest, OversizedRequestsAreRefusedBeforeAnythingIsStored) {
  std::vector<v1::TaskEvent> events;
  v1::ExecuteTaskRequest family;
  family.mutable_sim_episode()->set_family(std::string(6 << 20, 'f'));
  grpc::Status status = Execute(family, &events);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "sim_episode.family: 6291456 bytes, at most 64 allowed");

  v1::ExecuteTaskRequest padded;
  padded.set_instruction("stack the blocks");
  padded.GetReflection()->MutableUnknownFields(&padded)->AddLengthDelimited(99, std::string(6 << 20, 'u'));
  status = Execute(padded, &events);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("bytes of unknown fields (field numbers 99)"));
  EXPECT_TRUE(events.empty());
  EXPECT_TRUE(store_->ListTasks(10, "", v1::TASK_STATUS_UNSPECIFIED)->tasks.empty());
}

TEST_F(OrchestratorServiceTest, SmallUnknownFieldsAreNeverStored) {
  v1::ExecuteTaskRequest request;
  request.set_instruction("stack the blocks");
  request.GetReflection()->MutableUnknownFields(&request)->AddLengthDelimited(99, "from a newer client");
  std::vector<v1::TaskEvent> events;
  Execute(request, &events);
  ASSERT_FALSE(events.empty());
  auto stored = store_->GetTask(events.front().task_id());
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->request().instruction(), "stack the blocks");
  EXPECT_TRUE(stored->request().GetReflection()->GetUnknownFields(stored->request()).empty());
  ASSERT_TRUE(events.front().has_accepted());
  EXPECT_TRUE(events.front().accepted().request().GetReflection()
                  ->GetUnknownFields(events.front().accepted().request())
                  .empty());
}

// The records a store poisoned before requests were bounded still list, page by page, over gRPC.
TEST_F(OrchestratorServiceTest, ListTasksOverPoisonedRecordsFitsTheMessageLimit) {
  for (int i = 0; i < 3; ++i) {
    v1::ExecuteTaskRequest legacy;
    legacy.mutable_sim_episode()->set_family(std::string(6 << 20, 'f'));
    ASSERT_TRUE(store_->CreateTask(absl::StrCat("legacy", i), legacy, absl::Now()).ok());
  }
  for (uint32_t page_size : {0u, 3u}) {
    std::string token;
    int listed = 0;
    do {
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
      v1::ListTasksRequest request;
      request.set_page_size(page_size);
      request.set_page_token(token);
      v1::ListTasksResponse response;
      grpc::Status status = stub_->ListTasks(&context, request, &response);
      ASSERT_TRUE(status.ok()) << status.error_message();
      listed += response.tasks_size();
      token = response.next_page_token();
    } while (!token.empty());
    EXPECT_EQ(listed, 3);
  }
}

TEST_F(OrchestratorServiceTest, DeleteTaskRemovesFinishedTasksOnly) {
  v1::ExecuteTaskRequest request;
  request.set_instruction("assemble the kit");
  std::vector<v1::TaskEvent> events;
  Execute(request, &events);
  ASSERT_FALSE(events.empty());
  const std::string task_id = events.front().task_id();
  ASSERT_TRUE(store_->CreateTask("waiting", request, absl::Now()).ok());  // QUEUED

  auto call = [this](const std::string& id) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::DeleteTaskRequest del;
    del.set_task_id(id);
    v1::DeleteTaskResponse response;
    return stub_->DeleteTask(&context, del, &response);
  };
  EXPECT_EQ(call("waiting").error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(call("ghost").error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(call("").error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  ASSERT_TRUE(call(task_id).ok());
  EXPECT_EQ(store_->GetTask(task_id).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(call(task_id).error_code(), grpc::StatusCode::NOT_FOUND);
}

// Issue 17: "WatchTask.after_sequence >= 2^63 replays every event (signed overflow)".
TEST_F(OrchestratorServiceTest, WatchTaskAfterAHugeSequenceReplaysNothing) {
  v1::ExecuteTaskRequest request;
  request.set_instruction("assemble the kit");
  std::vector<v1::TaskEvent> events;
  Execute(request, &events);
  ASSERT_FALSE(events.empty());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  v1::WatchTaskRequest watch;
  watch.set_task_id(events.front().task_id());
  watch.set_after_sequence(uint64_t{1} << 63);
  auto reader = stub_->WatchTask(&context, watch);
  v1::WatchTaskResponse response;
  int replayed = 0;
  while (reader->Read(&response)) ++replayed;
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(replayed, 0);
}

// Issue 17: "options.deadline_s = 0.001 returns UNAVAILABLE with an orphan FAILED record".
TEST_F(OrchestratorServiceTest, ATinyTaskDeadlineIsDeadlineExceededWithNothingStored) {
  for (double deadline_s : {0.001, 0.5}) {
    v1::ExecuteTaskRequest request;
    request.set_instruction("stack the blocks");
    request.set_client_request_id(absl::StrCat("tiny-", deadline_s));
    request.mutable_options()->set_deadline_s(deadline_s);
    std::vector<v1::TaskEvent> events;
    grpc::Status status = Execute(request, &events);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr("options.deadline_s"));
    EXPECT_TRUE(events.empty());
  }
  EXPECT_TRUE(store_->ListTasks(10, "", v1::TASK_STATUS_UNSPECIFIED)->tasks.empty());
}

// A loopback listener that accepts TCP connections into its backlog but never speaks HTTP/2: calls to it hang
// until their deadline, so a task against it stays RUNNING for that long.
class BlackHole {
 public:
  BlackHole() {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address));
    listen(fd_, 16);
    socklen_t length = sizeof(address);
    getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length);
    address_ = absl::StrCat("127.0.0.1:", ntohs(address.sin_port));
  }
  ~BlackHole() { close(fd_); }
  const std::string& address() const { return address_; }

 private:
  int fd_ = -1;
  std::string address_;
};

// The hardware cell "lab" whose four dependencies accept connections and never answer.
struct SilentHardwareCell {
  SilentHardwareCell()
      : channel(grpc::CreateChannel(hole.address(), grpc::InsecureChannelCredentials())),
        arm(exs2d::arm::v1::ArmGatewayService::NewStub(channel)),
        grounding(exs2d::grounding::v1::GroundingService::NewStub(channel)),
        subtask(exs2d::subtask::v1::SubtaskService::NewStub(channel)),
        coordinator(exs2d::coordination::v1::CoordinationService::NewStub(channel)) {
    cell.cell_id = "lab";
    cell.simulated = false;
    cell.services = {arm.get(), grounding.get(), subtask.get(), coordinator.get(), "arm_gateway", "grounding",
                     "subtask_generator", "coordinator"};
  }

  BlackHole hole;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<exs2d::arm::v1::ArmGatewayService::Stub> arm;
  std::unique_ptr<exs2d::grounding::v1::GroundingService::Stub> grounding;
  std::unique_ptr<exs2d::subtask::v1::SubtaskService::Stub> subtask;
  std::unique_ptr<exs2d::coordination::v1::CoordinationService::Stub> coordinator;
  CellDependencies cell;
};

TEST(HardwareCellTest, ASecondTaskOnABusyHardwareCellIsRefusedOrQueued) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  EventLog events(store->get());
  SilentHardwareCell lab_cell;
  const CellDependencies& cell = lab_cell.cell;
  TaskManagerOptions options;
  options.loop.capture_timeout = absl::Seconds(2);  // The first task hangs this long on GetCellModel.
  options.queue_capacity = 1;
  TaskManager manager({cell}, options, store->get(), &events);

  auto make = [&](const std::string& id, bool wait) {
    v1::ExecuteTaskRequest request;
    request.set_instruction("stack all the blocks on the green zone");
    request.mutable_options()->set_wait_for_cell(wait);
    auto created = (*store)->CreateTask(id, request, absl::Now());
    EXPECT_TRUE(created.ok());
    return created->task;
  };
  const CellDependencies* lab = *manager.FindCell("lab");
  ASSERT_TRUE(manager.Start(lab, make("first", false)).ok());
  absl::Status second = manager.Start(lab, make("second", false));
  EXPECT_EQ(second.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(second.message(), HasSubstr("one task at a time"));
  // Asked to wait, it queues (capacity 1) and a further one is refused: the queue is full.
  EXPECT_TRUE(manager.Start(lab, make("third", true)).ok());
  EXPECT_THAT(manager.Start(lab, make("fourth", true)).message(), HasSubstr("queue"));
  // The queued task runs once the first has ended.
  EXPECT_TRUE(events.WaitForEvents("third", 0, absl::Seconds(20)));
  EXPECT_FALSE(manager.FinalStatus("first", absl::Seconds(20)).ok());
  EXPECT_FALSE(manager.FinalStatus("third", absl::Seconds(20)).ok());
  auto third = (*store)->GetTask("third");
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->status(), v1::TASK_STATUS_FAILED) << "it ran (and timed out on the silent cell)";
}

// A task refused by a busy hardware cell still got a task id: its stream is TaskAccepted then TaskFinished
// FAILED, and then the refusal's own code; a task cancelled while it waited in the queue ends the same way.
TEST(HardwareCellTest, ARefusedOrDequeuedTaskStreamsTaskAcceptedThenTaskFinished) {
  auto store = TaskStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  EventLog events(store->get());
  SilentHardwareCell lab_cell;
  const CellDependencies& cell = lab_cell.cell;
  TaskManagerOptions options;
  options.loop.capture_timeout = absl::Seconds(5);  // The first task holds the cell this long.
  TaskManager manager({cell}, options, store->get(), &events);
  int n = 0;
  OrchestratorServiceImpl service(store->get(), &events, &manager, [n]() mutable { return absl::StrCat("h", ++n); });
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  auto stub = v1::OrchestratorService::NewStub(
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));

  // The first task holds the cell (its GetCellModel hangs on the silent gateway until its deadline).
  grpc::ClientContext first_context;
  v1::ExecuteTaskRequest request;
  request.set_instruction("stack all the blocks on the green zone");
  auto first = stub->ExecuteTask(&first_context, request);
  v1::ExecuteTaskResponse first_event;
  ASSERT_TRUE(first->Read(&first_event));
  EXPECT_TRUE(first_event.event().has_accepted());

  grpc::ClientContext second_context;
  second_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  auto second = stub->ExecuteTask(&second_context, request);
  std::vector<v1::TaskEvent> refused;
  v1::ExecuteTaskResponse response;
  while (second->Read(&response)) refused.push_back(response.event());
  const grpc::Status refusal = second->Finish();
  EXPECT_EQ(refusal.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << refusal.error_message();
  ASSERT_EQ(refused.size(), 2u);
  EXPECT_EQ(refused[0].task_id(), "h2");
  EXPECT_TRUE(refused[0].has_accepted());
  EXPECT_EQ(refused[0].accepted().request().instruction(), request.instruction());
  ASSERT_TRUE(refused[1].has_finished());
  EXPECT_EQ(refused[1].finished().status(), v1::TASK_STATUS_FAILED);
  EXPECT_THAT(refused[1].finished().status_message(), HasSubstr("one task at a time"));
  EXPECT_EQ((*store)->GetTask("h2")->status(), v1::TASK_STATUS_FAILED);

  // Queued, then cancelled before it ran.
  v1::ExecuteTaskRequest waiting = request;
  waiting.mutable_options()->set_wait_for_cell(true);
  auto queued = (*store)->CreateTask("queued", waiting, absl::Now());
  ASSERT_TRUE(queued.ok());
  ASSERT_TRUE(manager.Start(*manager.FindCell("lab"), queued->task).ok());
  ASSERT_TRUE(manager.Cancel("queued", "operator changed their mind").ok());
  auto dequeued = (*store)->ListEvents("queued", 0);
  ASSERT_TRUE(dequeued.ok());
  ASSERT_EQ(dequeued->size(), 2u);
  EXPECT_TRUE((*dequeued)[0].has_accepted());
  ASSERT_TRUE((*dequeued)[1].has_finished());
  EXPECT_EQ((*dequeued)[1].finished().status(), v1::TASK_STATUS_CANCELLED);
  EXPECT_EQ((*dequeued)[1].finished().status_message(), "operator changed their mind");

  first_context.TryCancel();
  while (first->Read(&first_event)) {
  }
  first->Finish().ok();
  server->Shutdown();
}

}  // namespace
}  // namespace exs2d::orchestrator
