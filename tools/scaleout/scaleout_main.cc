// exs2d_scaleout_load: the grounding scale-out load generator (issue 18 point 5; tools/scaleout/README.md).
//
// Takes one observation of a sim episode from a real arm gateway (--arm_gateway: ResetWorld to --family /
// --seed, Capture, and the cell's workspace from GetCellModel), sends it once to every replica with
// DescribeScene (so each replica holds it and returns its content id), then drives GroundSubtask calls that
// name it by `observation_id` only (a few hundred bytes each, not the 2 MB frame) closed-loop:
// --in_flight_per_replica calls in flight per replica, either on one channel per replica
// (--balancing=per_replica) or on one round-robin channel over all of them, as the orchestrator does
// (--balancing=round_robin, common/client ChannelFactory), until
// --calls calls or --duration_s seconds. Before and after the load it reads every replica's
// exs2d_rpc_server_handled_total from its /metrics (--metrics, same order as --targets), so the JSON shows
// how many calls each replica really answered.
//
//   exs2d_scaleout_load --arm_gateway=127.0.0.1:5004 --targets=127.0.0.1:5001,127.0.0.1:5002
//       --metrics=127.0.0.1:9001,127.0.0.1:9002 --in_flight_per_replica=4 --calls=4000 --duration_s=20
//       --out=out/scaleout/run.json
//
// Output JSON (--out, and stdout): replicas, balancing, in_flight_per_replica, calls_ok, calls_failed,
// wall_s, calls_per_s, latency_ms {p50, p90, p99, max}, per_replica [{target, metrics, calls_sent (per
// channel; round_robin: null), ground_subtask_ok (from /metrics), describe_scene, calls_per_s}],
// load_average_1min {start, end}, host_cores, pinning (as given), client_cpu_s and client_cpu_per_call_us,
// request_bytes, observation_bytes, episode; with --replica_pids also per replica cpu_s, core_share (its CPU
// seconds per wall second: how much of its core it got) and calls_per_cpu_s. Exit: 0 when the JSON was
// written and every call succeeded; 1 when a call failed or the metrics disagree with what was sent; 2 on a
// bad flag or start-up failure.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "common/client/channel_factory.h"
#include "exs2d/arm/v1/arm_gateway.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "tools/scaleout/closed_loop_load.h"
#include "tools/scaleout/rpc_counts.h"

ABSL_FLAG(std::string, targets, "", "Comma-separated host:port of the grounding replicas.");
ABSL_FLAG(std::string, metrics, "",
          "Comma-separated host:port of their /metrics endpoints, in --targets order (empty: not read).");
ABSL_FLAG(std::string, balancing, "per_replica",
          "per_replica (one channel per replica, in_flight calls on each) or round_robin (one channel over "
          "all replicas, in_flight x replicas calls on it, as the orchestrator's client does).");
ABSL_FLAG(int, in_flight_per_replica, 4, "Calls in flight per replica (closed loop).");
ABSL_FLAG(int64_t, calls, 2000, "Calls to start in all (the load stops at --calls or --duration_s).");
ABSL_FLAG(double, duration_s, 20, "Start no call after this many seconds.");
ABSL_FLAG(int, warmup_calls, 10, "Unmeasured GroundSubtask calls per replica before the load.");
ABSL_FLAG(double, call_timeout_s, 10, "Deadline per call.");
ABSL_FLAG(std::string, family, "blocks-in-bowls", "Task family of the observed episode.");
ABSL_FLAG(uint64_t, seed, 1, "Seed of the observed episode (eval split).");
ABSL_FLAG(std::string, arm_gateway, "",
          "host:port of a sim arm gateway: the observation is its Capture of the episode, the workspace its "
          "cell's.");
ABSL_FLAG(std::string, replica_pids, "",
          "Comma-separated process ids of the replicas on this host, in --targets order (empty: not read): "
          "each one's CPU time over the load, from /proc/<pid>/stat.");
ABSL_FLAG(std::string, pinning, "", "How the replicas and this process are pinned (recorded as given).");
ABSL_FLAG(std::string, label, "", "A name for this run (recorded).");
ABSL_FLAG(std::string, out, "", "JSON output file (also printed).");

namespace {

namespace gv1 = exs2d::grounding::v1;
using exs2d::scaleout::RpcCounts;

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "exs2d_scaleout_load: %s\n", std::string(status.message()).c_str());
  return 2;
}

double LoadAverage() {
  double one_minute = -1.0;
  std::ifstream in("/proc/loadavg");
  in >> one_minute;
  return one_minute;
}

// User + system CPU seconds of a process on this host (/proc/<pid>/stat fields 14 and 15), or -1.
double ProcessCpuSeconds(const std::string& pid) {
  std::ifstream in("/proc/" + pid + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t close = text.rfind(')');  // The command name may hold spaces.
  if (close == std::string::npos) return -1.0;
  std::vector<std::string> fields = absl::StrSplit(text.substr(close + 2), ' ');
  double utime = 0, stime = 0;
  if (fields.size() < 13 || !absl::SimpleAtod(fields[11], &utime) || !absl::SimpleAtod(fields[12], &stime)) {
    return -1.0;
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

std::vector<std::string> List(const std::string& flag) {
  return absl::StrSplit(flag, ',', absl::SkipWhitespace());
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> Channel(const std::string& target, bool round_robin) {
  exs2d::ChannelOptions options;
  options.target = target;
  options.load_balancing = round_robin ? exs2d::ChannelOptions::LoadBalancing::kRoundRobin
                                       : exs2d::ChannelOptions::LoadBalancing::kPickFirst;
  options.keepalive_time = absl::ZeroDuration();
  return exs2d::ChannelFactory::Create(options);
}

// The request every call sends: the episode's first subtask, its observation by id only.
struct Prepared {
  gv1::DescribeSceneRequest describe;
  gv1::GroundSubtaskRequest ground;  // observation_id filled in after DescribeScene.
};

absl::StatusOr<Prepared> Prepare() {
  const std::string address = absl::GetFlag(FLAGS_arm_gateway);
  if (address.empty()) return absl::InvalidArgumentError("--arm_gateway: no address given");
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = Channel(address, /*round_robin=*/false);
  if (!channel.ok()) return channel.status();
  auto arm = exs2d::arm::v1::ArmGatewayService::NewStub(*channel);
  const auto deadline = [] { return absl::ToChronoTime(absl::Now() + absl::Seconds(120)); };
  exs2d::arm::v1::ResetWorldRequest reset_request;
  reset_request.set_family(absl::GetFlag(FLAGS_family));
  reset_request.set_seed(absl::GetFlag(FLAGS_seed));
  reset_request.set_split(exs2d::arm::v1::TASK_SPLIT_EVAL);
  exs2d::arm::v1::ResetWorldResponse reset;
  grpc::ClientContext reset_context;
  reset_context.set_deadline(deadline());
  if (grpc::Status s = arm->ResetWorld(&reset_context, reset_request, &reset); !s.ok()) {
    return absl::UnavailableError(
        absl::StrCat("--arm_gateway ", address, ": ResetWorld: ", s.error_message()));
  }
  if (reset.ground_truth().subtasks().empty())
    return absl::InvalidArgumentError("--family: the episode has no subtask");
  exs2d::arm::v1::CaptureResponse capture;
  grpc::ClientContext capture_context;
  capture_context.set_deadline(deadline());
  if (grpc::Status s = arm->Capture(&capture_context, exs2d::arm::v1::CaptureRequest(), &capture); !s.ok()) {
    return absl::UnavailableError(absl::StrCat("--arm_gateway ", address, ": Capture: ", s.error_message()));
  }
  exs2d::arm::v1::GetCellModelResponse cell;
  grpc::ClientContext cell_context;
  cell_context.set_deadline(deadline());
  if (grpc::Status s = arm->GetCellModel(&cell_context, exs2d::arm::v1::GetCellModelRequest(), &cell);
      !s.ok()) {
    return absl::UnavailableError(
        absl::StrCat("--arm_gateway ", address, ": GetCellModel: ", s.error_message()));
  }
  Prepared prepared;
  *prepared.describe.mutable_observation() = capture.observation();
  *prepared.describe.mutable_workspace() = cell.workspace();
  *prepared.ground.mutable_workspace() = cell.workspace();
  *prepared.ground.mutable_subtask() = reset.ground_truth().subtasks(0);
  prepared.ground.set_instruction(reset.instruction());
  return prepared;
}

absl::StatusOr<std::string> Describe(const std::shared_ptr<grpc::Channel>& channel, const Prepared& prepared,
                                     const std::string& target) {
  auto stub = gv1::GroundingService::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(30)));
  gv1::DescribeSceneResponse response;
  grpc::Status status = stub->DescribeScene(&context, prepared.describe, &response);
  if (!status.ok()) {
    return absl::UnavailableError(absl::StrCat("DescribeScene on ", target, ": ", status.error_message()));
  }
  if (response.observation_id().empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat(target, " returned no observation_id (limits.observation_store_capacity is 0 there)"));
  }
  return response.observation_id();
}

absl::Status Warmup(const std::shared_ptr<grpc::Channel>& channel, const gv1::GroundSubtaskRequest& request,
                    const std::string& target) {
  auto stub = gv1::GroundingService::NewStub(channel);
  for (int i = 0; i < absl::GetFlag(FLAGS_warmup_calls); ++i) {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(30)));
    gv1::GroundSubtaskResponse response;
    grpc::Status status = stub->GroundSubtask(&context, request, &response);
    if (!status.ok()) {
      return absl::UnavailableError(absl::StrCat("GroundSubtask (warm-up) on ", target, ": ",
                                                 status.error_code(), " ", status.error_message()));
    }
  }
  return absl::OkStatus();
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  const std::vector<std::string> targets = List(absl::GetFlag(FLAGS_targets));
  const std::vector<std::string> metrics = List(absl::GetFlag(FLAGS_metrics));
  const std::string balancing = absl::GetFlag(FLAGS_balancing);
  if (targets.empty()) return Fail(absl::InvalidArgumentError("--targets: no replica given"));
  if (!metrics.empty() && metrics.size() != targets.size()) {
    return Fail(absl::InvalidArgumentError("--metrics: give one per --targets entry, in the same order"));
  }
  if (balancing != "per_replica" && balancing != "round_robin") {
    return Fail(absl::InvalidArgumentError(
        absl::StrCat("--balancing: '", balancing, "' (per_replica or round_robin)")));
  }
  const std::vector<std::string> pids = List(absl::GetFlag(FLAGS_replica_pids));
  if (!pids.empty() && pids.size() != targets.size()) {
    return Fail(
        absl::InvalidArgumentError("--replica_pids: give one per --targets entry, in the same order"));
  }
  const int in_flight = absl::GetFlag(FLAGS_in_flight_per_replica);
  if (in_flight < 1) return Fail(absl::InvalidArgumentError("--in_flight_per_replica: must be >= 1"));

  absl::StatusOr<Prepared> prepared = Prepare();
  if (!prepared.ok()) return Fail(prepared.status());

  // One direct channel per replica: DescribeScene must reach every replica, whatever the balancing.
  std::vector<std::shared_ptr<grpc::Channel>> direct;
  std::string observation_id;
  for (const std::string& target : targets) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = Channel(target, /*round_robin=*/false);
    if (!channel.ok()) return Fail(channel.status());
    direct.push_back(*channel);
    absl::StatusOr<std::string> id = Describe(*channel, *prepared, target);
    if (!id.ok()) return Fail(id.status());
    if (!observation_id.empty() && *id != observation_id) {
      return Fail(
          absl::InternalError(absl::StrCat(target, " named the observation ", *id, ", another replica ",
                                           observation_id, ": ids must be content hashes")));
    }
    observation_id = *id;
  }
  prepared->ground.set_observation_id(observation_id);
  for (size_t i = 0; i < targets.size(); ++i) {
    if (absl::Status s = Warmup(direct[i], prepared->ground, targets[i]); !s.ok()) return Fail(s);
  }

  std::vector<exs2d::scaleout::LoadTarget> load_targets;
  exs2d::scaleout::LoadOptions options;
  options.max_calls = absl::GetFlag(FLAGS_calls);
  options.max_duration = absl::Seconds(absl::GetFlag(FLAGS_duration_s));
  options.call_timeout = absl::Seconds(absl::GetFlag(FLAGS_call_timeout_s));
  if (balancing == "per_replica") {
    for (size_t i = 0; i < targets.size(); ++i) load_targets.push_back({targets[i], direct[i]});
    options.in_flight_per_target = in_flight;
  } else {
    absl::StatusOr<std::string> target = exs2d::MakeStaticTarget(targets);
    if (!target.ok()) return Fail(target.status());
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = Channel(*target, /*round_robin=*/true);
    if (!channel.ok()) return Fail(channel.status());
    // Connect every subchannel before the clock starts, so the first calls are not all on one replica.
    (*channel)->GetState(/*try_to_connect=*/true);
    (*channel)->WaitForConnected(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
    if (absl::Status s = Warmup(*channel, prepared->ground, *target); !s.ok()) return Fail(s);
    load_targets.push_back({"round_robin " + *target, *channel});
    options.in_flight_per_target = in_flight * static_cast<int>(targets.size());
  }

  std::vector<RpcCounts> before(metrics.size()), after(metrics.size());
  for (size_t i = 0; i < metrics.size(); ++i) {
    absl::StatusOr<RpcCounts> counts = exs2d::scaleout::ScrapeRpcCounts(metrics[i], absl::Seconds(5));
    if (!counts.ok()) return Fail(counts.status());
    before[i] = *std::move(counts);
  }
  std::vector<double> cpu_before;
  for (const std::string& pid : pids) cpu_before.push_back(ProcessCpuSeconds(pid));
  const double load_start = LoadAverage();
  absl::StatusOr<exs2d::scaleout::LoadResult> result =
      exs2d::scaleout::ClosedLoopLoad::Run(options, load_targets, prepared->ground);
  if (!result.ok()) return Fail(result.status());
  const double load_end = LoadAverage();
  std::vector<double> cpu_after;
  for (const std::string& pid : pids) cpu_after.push_back(ProcessCpuSeconds(pid));
  for (size_t i = 0; i < metrics.size(); ++i) {
    absl::StatusOr<RpcCounts> counts = exs2d::scaleout::ScrapeRpcCounts(metrics[i], absl::Seconds(5));
    if (!counts.ok()) return Fail(counts.status());
    after[i] = *std::move(counts);
  }

  const auto rate = [&](double calls) { return result->wall_s > 0 ? calls / result->wall_s : 0.0; };
  nlohmann::json per_replica = nlohmann::json::array();
  double landed = 0.0;
  for (size_t i = 0; i < targets.size(); ++i) {
    nlohmann::json replica = {{"target", targets[i]}, {"metrics", metrics.empty() ? "" : metrics[i]}};
    replica["calls_sent"] = balancing == "per_replica"
                                ? nlohmann::json(result->per_target[i].ok + result->per_target[i].failed)
                                : nlohmann::json(nullptr);
    if (!metrics.empty()) {
      const double ok = exs2d::scaleout::CountDelta(before[i], after[i], "GroundSubtask", "OK");
      landed += ok;
      replica["ground_subtask_ok"] = ok;
      replica["ground_subtask_failed"] =
          exs2d::scaleout::CountDelta(before[i], after[i], "GroundSubtask") - ok;
      replica["describe_scene"] = exs2d::scaleout::CountDelta(before[i], after[i], "DescribeScene");
      replica["calls_per_s"] = rate(ok);
    } else {
      replica["calls_per_s"] = rate(static_cast<double>(result->per_target[i].ok));
    }
    if (!pids.empty() && cpu_before[i] >= 0 && cpu_after[i] >= 0) {
      // How much of its core the replica got, and what it did with each CPU second.
      const double cpu_s = cpu_after[i] - cpu_before[i];
      replica["pid"] = pids[i];
      replica["cpu_s"] = cpu_s;
      replica["core_share"] = result->wall_s > 0 ? cpu_s / result->wall_s : 0.0;
      const double ok = replica.value("ground_subtask_ok", static_cast<double>(result->per_target[i].ok));
      replica["calls_per_cpu_s"] = cpu_s > 0 ? ok / cpu_s : 0.0;
    }
    per_replica.push_back(replica);
  }
  const double calls = static_cast<double>(result->ok + result->failed);
  nlohmann::json out = {
      {"bench", "grounding_scaleout"},
      {"label", absl::GetFlag(FLAGS_label)},
      {"replicas", targets.size()},
      {"balancing", balancing},
      {"in_flight_per_replica", in_flight},
      {"calls_ok", result->ok},
      {"calls_failed", result->failed},
      {"errors", result->errors},
      {"wall_s", result->wall_s},
      {"calls_per_s", rate(static_cast<double>(result->ok))},
      {"latency_ms",
       {{"p50", exs2d::scaleout::Quantile(result->latency_ms, 0.5)},
        {"p90", exs2d::scaleout::Quantile(result->latency_ms, 0.9)},
        {"p99", exs2d::scaleout::Quantile(result->latency_ms, 0.99)},
        {"max", result->latency_ms.empty() ? 0.0 : result->latency_ms.back()}}},
      {"per_replica", per_replica},
      {"metrics_calls_ok", metrics.empty() ? nlohmann::json(nullptr) : nlohmann::json(landed)},
      {"load_average_1min", {{"start", load_start}, {"end", load_end}}},
      {"host_cores", std::thread::hardware_concurrency()},
      {"pinning", absl::GetFlag(FLAGS_pinning)},
      {"client_cpu_s", result->client_cpu_s},
      {"client_cpu_per_call_us", calls > 0 ? 1e6 * result->client_cpu_s / calls : 0.0},
      {"request_bytes", prepared->ground.ByteSizeLong()},
      {"observation_bytes", prepared->describe.observation().ByteSizeLong()},
      {"episode",
       {{"family", absl::GetFlag(FLAGS_family)}, {"seed", absl::GetFlag(FLAGS_seed)}, {"split", "eval"}}},
      {"limits", {{"calls", options.max_calls}, {"duration_s", absl::GetFlag(FLAGS_duration_s)}}},
  };
  const std::string text = out.dump(2);
  std::printf("%s\n", text.c_str());
  if (const std::string path = absl::GetFlag(FLAGS_out); !path.empty()) {
    std::ofstream file(path, std::ios::trunc);
    file << text << "\n";
    file.close();
    if (!file) return Fail(absl::InternalError(absl::StrCat("--out: cannot write ", path)));
  }
  if (result->failed > 0) return 1;
  // The metrics must account for every call this process saw succeed (other clients may only add to them).
  if (!metrics.empty() && landed < static_cast<double>(result->ok)) {
    std::fprintf(stderr,
                 "exs2d_scaleout_load: the replicas' /metrics count %.0f GroundSubtask OK, %lld were sent\n",
                 landed, static_cast<long long>(result->ok));
    return 1;
  }
  return 0;
}
