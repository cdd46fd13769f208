// Metrics across the stack (issue 18 point 1): the five services with /metrics on, one simulated task run
// through the public API plus one refused request, then
//   - every service's scrape passes `promtool check metrics` (the reference parser and linter) and holds the
//     metrics that service owns (RPC counts per method and code everywhere; task outcomes, rounds and stage
//     times in the orchestrator; backend latencies in grounding and the subtask generator; worlds and arm
//     outcomes in the gateway);
//   - the orchestrator's port (its /metrics and the console) runs with server.metrics_auth.token_file: a
//     request without the token is 401, one with it is answered;
//   - a real Prometheus server (Debian's `prometheus`, loopback, temporary storage, bounded in time) scrapes
//     every service (the orchestrator with its token as `authorization.credentials_file`) and answers
//     queries over its HTTP API: every target up, the finished task counted, the
//     refused request counted with its code, and one series of grounding calls per replica;
//   - with server.metrics_tls, a service's port is HTTPS: Prometheus scrapes it trusting the CA, and a plain
//     HTTP request gets no figures.
#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "common/server/test/test_certificates.h"
#include "nlohmann/json.hpp"
#include "tests/integration/service_stack.h"
#include "tests/integration/task_client.h"

namespace exs2d::integration {
namespace {

namespace v1 = ::exs2d::orchestrator::v1;
using ::testing::HasSubstr;

// "127.0.0.1:9000" -> {"127.0.0.1", 9000}.
std::pair<std::string, int> HostPort(const std::string& address) {
  const std::size_t colon = address.rfind(':');
  return {address.substr(0, colon), std::stoi(address.substr(colon + 1))};
}

// GET `path`; `authorization`, when set, is sent as the Authorization header.
absl::StatusOr<std::string> HttpGet(const std::string& address, const std::string& path,
                                    const std::string& authorization = "") {
  const auto [host, port] = HostPort(address);
  httplib::Client client(host, port);
  client.set_connection_timeout(5, 0);
  client.set_read_timeout(10, 0);
  httplib::Headers headers;
  if (!authorization.empty()) headers.emplace("Authorization", authorization);
  httplib::Result result = client.Get(path.c_str(), headers);
  if (!result) return absl::UnavailableError(absl::StrCat(address, path, ": ", httplib::to_string(result.error())));
  if (result->status != 200) {
    return absl::UnavailableError(absl::StrCat(address, path, ": HTTP ", result->status, ": ", result->body));
  }
  return result->body;
}

// Runs a shell command; returns {exit status, output}.
std::pair<int, std::string> RunShell(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  std::string output;
  char buffer[512];
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  return {pclose(pipe), output};
}

// The Prometheus server as a child process, killed with the test.
class PrometheusProcess final {
 public:
  ~PrometheusProcess() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    for (int i = 0; i < 100; ++i) {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }

  // `credentials_files`: by job, the file holding the bearer token that job's target requires.
  // `https_ca_files`: by job, the CA bundle of a target scraped over HTTPS.
  absl::Status Start(const std::string& dir, const std::string& listen,
                     const std::vector<std::pair<std::string, std::string>>& targets,
                     const std::map<std::string, std::string>& credentials_files = {},
                     const std::map<std::string, std::string>& https_ca_files = {}) {
    dir_ = dir;
    std::ofstream config(dir + "/prometheus.yml");
    config << "global:\n  scrape_interval: 1s\n  scrape_timeout: 1s\n  evaluation_interval: 1s\nscrape_configs:\n";
    for (const auto& [job, address] : targets) {
      config << "  - job_name: '" << job << "'\n    static_configs:\n      - targets: ['" << address << "']\n";
      auto credentials = credentials_files.find(job);
      if (credentials != credentials_files.end()) {
        config << "    authorization:\n      credentials_file: '" << credentials->second << "'\n";
      }
      auto https = https_ca_files.find(job);
      if (https != https_ca_files.end()) {
        config << "    scheme: https\n    tls_config:\n      ca_file: '" << https->second << "'\n";
      }
    }
    config.close();
    pid_ = fork();
    if (pid_ < 0) return absl::InternalError("fork failed");
    if (pid_ == 0) {
      const std::string log = dir + "/prometheus.log";
      std::FILE* out = std::freopen(log.c_str(), "w", stdout);
      if (out != nullptr) dup2(fileno(stdout), STDERR_FILENO);
      const std::string config_flag = "--config.file=" + dir + "/prometheus.yml";
      const std::string storage_flag = "--storage.tsdb.path=" + dir + "/data";
      const std::string listen_flag = "--web.listen-address=" + listen;
      execlp("prometheus", "prometheus", config_flag.c_str(), storage_flag.c_str(), listen_flag.c_str(),
             "--storage.tsdb.retention.time=1h", static_cast<char*>(nullptr));
      std::_Exit(127);
    }
    return absl::OkStatus();
  }

  std::string LogTail() const {
    std::ifstream in(dir_ + "/prometheus.log");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return text.size() > 3000 ? text.substr(text.size() - 3000) : text;
  }

 private:
  pid_t pid_ = -1;
  std::string dir_;
};

// GET /api/v1/query; the "result" array of a successful instant query.
absl::StatusOr<nlohmann::json> Query(const std::string& prometheus, const std::string& promql) {
  const std::string path = "/api/v1/query?query=" + httplib::detail::encode_query_param(promql);
  absl::StatusOr<std::string> body = HttpGet(prometheus, path);
  if (!body.ok()) return body.status();
  nlohmann::json reply = nlohmann::json::parse(*body, nullptr, /*allow_exceptions=*/false);
  if (reply.is_discarded() || reply.value("status", "") != "success") {
    return absl::InternalError(absl::StrCat("query ", promql, ": ", *body));
  }
  return reply["data"]["result"];
}

// The value of a one-series instant query result; -1 when empty.
double ScalarOf(const nlohmann::json& result) {
  if (!result.is_array() || result.empty()) return -1;
  return std::stod(result[0]["value"][1].get<std::string>());
}

TEST(MetricsTest, EveryServiceIsScrapedByPrometheusAndAnswersQueries) {
  const std::string scratch = ::testing::TempDir() + "/exs2d-metrics-test";
  std::filesystem::remove_all(scratch);
  std::filesystem::create_directories(scratch);
  // The orchestrator's port (metrics and the console) answers only its read-only metrics token.
  const std::string metrics_token = "metrics-viewer-7f3a9c";
  const std::string token_file = scratch + "/orchestrator-metrics-token";
  std::ofstream(token_file) << metrics_token << "\n";
  ServiceStackOptions options;
  options.metrics = true;
  options.grounding_replicas = 2;
  options.orchestrator_env = {"EXS2D_ORCHESTRATOR_SERVER_METRICS_AUTH_TOKEN_FILE=" + token_file};
  absl::StatusOr<std::unique_ptr<ServiceStack>> started = ServiceStack::Start(options);
  ASSERT_TRUE(started.ok()) << started.status();
  ServiceStack& stack = **started;
  ASSERT_EQ(stack.metrics_targets().size(), 6u) << stack.LogTails();

  const TaskRun run = ExecuteTask(stack.orchestrator(),
                                  SimTaskRequest("blocks-in-bowls", 3, v1::EXECUTION_MODE_DUAL), kSimTaskClientTimeout);
  ASSERT_TRUE(run.has_finished) << EventSummary(run) << stack.LogTails();
  ASSERT_EQ(run.finished.status(), v1::TASK_STATUS_SUCCEEDED) << run.finished.status_message();

  // One refused request: GetTask without a task id.
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::GetTaskRequest request;
    v1::GetTaskResponse response;
    EXPECT_EQ(stack.orchestrator()->GetTask(&context, request, &response).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }

  const std::map<std::string, std::vector<std::string>> expected = {
      {"orchestrator",
       {"exs2d_tasks_finished_total{status=\"SUCCEEDED\"} 1", "exs2d_task_rounds_bucket",
        "exs2d_task_stage_seconds_bucket{stage=\"ground\"", "exs2d_tasks_running 0",
        "exs2d_task_queue_depth 0", "exs2d_task_store_bytes",
        "grpc_method=\"ExecuteTask\",grpc_type=\"server_stream\",grpc_code=\"OK\"",
        "grpc_method=\"GetTask\",grpc_type=\"unary\",grpc_code=\"INVALID_ARGUMENT\""}},
      {"arm_gateway",
       {"exs2d_arm_gateway_worlds 1",
        "exs2d_arm_round_outcomes_total{arm=", "exs2d_arm_round_motion_seconds_count"}},
      {"coordinator", {"grpc_method=\"PlanRound\""}},
      {"subtask_generator",
       {"exs2d_subtask_backend_seconds_count{backend=\"rules\",operation=\"GenerateSubtasks\"} 1"}},
      {"grounding-1", {"exs2d_grounding_backend_seconds_bucket{backend=\"classical\""}},
      {"grounding-2", {"exs2d_grounding_backend_seconds_bucket{backend=\"classical\""}},
  };
  for (const auto& [service, address] : stack.metrics_targets()) {
    SCOPED_TRACE(service);
    const bool guarded = service == "orchestrator";
    if (guarded) {
      for (const char* path : {"/metrics", "/"}) {
        absl::StatusOr<std::string> anonymous = HttpGet(address, path);
        ASSERT_FALSE(anonymous.ok()) << path;
        EXPECT_THAT(anonymous.status().message(), HasSubstr("HTTP 401")) << path;
      }
      EXPECT_TRUE(HttpGet(address, "/", "Bearer " + metrics_token).ok()) << "the console, with the token";
    }
    absl::StatusOr<std::string> scrape =
        HttpGet(address, "/metrics", guarded ? "Bearer " + metrics_token : "");
    ASSERT_TRUE(scrape.ok()) << scrape.status();
    EXPECT_THAT(*scrape, HasSubstr(absl::StrCat("exs2d_service_info{service=\"",
                                                service.rfind("grounding", 0) == 0 ? "grounding" : service, "\"} 1")));
    EXPECT_THAT(*scrape, HasSubstr("exs2d_rpc_server_handled_total{grpc_service="));
    for (const std::string& text : expected.at(service)) EXPECT_THAT(*scrape, HasSubstr(text));
    const std::string file = absl::StrCat(scratch, "/", service, ".txt");
    std::ofstream(file) << *scrape;
    const auto [status, output] = RunShell("promtool check metrics < " + file);
    EXPECT_EQ(status, 0) << "promtool check metrics on " << service << ":\n" << output;
  }

  absl::StatusOr<std::string> listen = UnusedLoopbackAddress();
  ASSERT_TRUE(listen.ok()) << listen.status();
  PrometheusProcess prometheus;
  // Prometheus authenticates to the orchestrator's target with the token file (scrape `authorization`).
  ASSERT_TRUE(
      prometheus.Start(scratch, *listen, stack.metrics_targets(), {{"orchestrator", token_file}}).ok());

  // Every target scraped and up, within a bound (Prometheus starts in a few seconds, scrapes every second).
  const absl::Time deadline = absl::Now() + absl::Seconds(60);
  double up = -1;
  while (absl::Now() < deadline) {
    absl::StatusOr<nlohmann::json> result = Query(*listen, "sum(up)");
    if (result.ok() && ScalarOf(*result) == 6) {
      // A scrape after the task: the finished task's counter is in.
      absl::StatusOr<nlohmann::json> finished =
          Query(*listen, "sum(exs2d_tasks_finished_total{job=\"orchestrator\",status=\"SUCCEEDED\"})");
      if (finished.ok() && ScalarOf(*finished) >= 1) {
        up = 6;
        break;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ASSERT_EQ(up, 6) << "Prometheus did not scrape all 6 targets in time; its log:\n" << prometheus.LogTail();

  absl::StatusOr<nlohmann::json> refused = Query(
      *listen, "sum(exs2d_rpc_server_handled_total{job=\"orchestrator\",grpc_method=\"GetTask\",grpc_code=\"INVALID_ARGUMENT\"})");
  ASSERT_TRUE(refused.ok()) << refused.status();
  EXPECT_EQ(ScalarOf(*refused), 1);

  // One series of GroundSubtask calls per replica (the round-robin target spreads calls over both).
  absl::StatusOr<nlohmann::json> per_replica = Query(
      *listen, "sum by (job) (exs2d_rpc_server_handled_total{grpc_method=\"GroundSubtask\",grpc_code=\"OK\"})");
  ASSERT_TRUE(per_replica.ok()) << per_replica.status();
  std::set<std::string> jobs;
  for (const nlohmann::json& series : *per_replica) jobs.insert(series["metric"]["job"].get<std::string>());
  EXPECT_EQ(jobs, (std::set<std::string>{"grounding-1", "grounding-2"})) << per_replica->dump();

  absl::StatusOr<nlohmann::json> stage = Query(*listen, "sum(exs2d_task_stage_seconds_count{stage=\"execute\"})");
  ASSERT_TRUE(stage.ok()) << stage.status();
  EXPECT_EQ(ScalarOf(*stage), 1);
}

// server.metrics_tls: a service's /metrics over HTTPS with its gRPC certificate, the metrics token required;
// a real Prometheus that trusts the CA scrapes it, and a plain-HTTP request gets no figures.
TEST(MetricsTest, AMetricsPortWithTlsIsScrapedOverHttpsByPrometheus) {
  const std::string scratch = ::testing::TempDir() + "/exs2d-metrics-https-test";
  std::filesystem::remove_all(scratch);
  absl::StatusOr<testing::TestCertificates> pki = testing::MakeTestCertificates(scratch + "/pki");
  ASSERT_TRUE(pki.ok()) << pki.status();
  const std::string token_file = scratch + "/metrics-token";
  std::ofstream(token_file) << "metrics-viewer-https-31b7\n";
  testing::ServiceProcessOptions options;
  options.binary = testing::BinaryPath("exs2d_coordinator");
  options.args = {"--config", testing::SourcePath("services/coordinator/config.yaml")};
  options.env = {"EXS2D_COORDINATOR_SERVER_TLS_CERT_FILE=" + pki->server_cert,
                 "EXS2D_COORDINATOR_SERVER_TLS_KEY_FILE=" + pki->server_key,
                 "EXS2D_COORDINATOR_SERVER_METRICS_PORT=-1", "EXS2D_COORDINATOR_SERVER_METRICS_TLS=true",
                 "EXS2D_COORDINATOR_SERVER_METRICS_AUTH_TOKEN_FILE=" + token_file};
  options.log_path = scratch + "/coordinator.log";
  absl::StatusOr<std::unique_ptr<testing::ServiceProcess>> coordinator =
      testing::ServiceProcess::Start(options);
  ASSERT_TRUE(coordinator.ok()) << coordinator.status();
  std::string address;
  std::ifstream log(options.log_path);
  for (std::string line; std::getline(log, line);) {
    if (line.rfind("EXS2D_METRICS ", 0) == 0) address = line.substr(std::string("EXS2D_METRICS ").size());
  }
  ASSERT_FALSE(address.empty()) << (*coordinator)->log_tail();

  const auto [host, port] = HostPort(address);
  httplib::SSLClient client(host, port);
  client.set_ca_cert_path(pki->ca_cert.c_str());
  client.enable_server_certificate_verification(true);
  httplib::Result anonymous = client.Get("/metrics");
  ASSERT_TRUE(anonymous) << httplib::to_string(anonymous.error());
  EXPECT_EQ(anonymous->status, 401);
  httplib::Result scrape = client.Get("/metrics", {{"Authorization", "Bearer metrics-viewer-https-31b7"}});
  ASSERT_TRUE(scrape) << httplib::to_string(scrape.error());
  EXPECT_EQ(scrape->status, 200);
  EXPECT_THAT(scrape->body, HasSubstr("exs2d_service_info{service=\"coordinator\"} 1"));
  absl::StatusOr<std::string> cleartext = HttpGet(address, "/metrics", "Bearer metrics-viewer-https-31b7");
  EXPECT_FALSE(cleartext.ok()) << "plain HTTP on the HTTPS port answered: " << *cleartext;

  absl::StatusOr<std::string> listen = UnusedLoopbackAddress();
  ASSERT_TRUE(listen.ok()) << listen.status();
  PrometheusProcess prometheus;
  ASSERT_TRUE(prometheus
                  .Start(scratch, *listen, {{"coordinator", address}}, {{"coordinator", token_file}},
                         {{"coordinator", pki->ca_cert}})
                  .ok());
  const absl::Time deadline = absl::Now() + absl::Seconds(60);
  double up = -1;
  while (absl::Now() < deadline && up != 1) {
    absl::StatusOr<nlohmann::json> result = Query(*listen, "sum(up{job=\"coordinator\"})");
    if (result.ok()) up = ScalarOf(*result);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  EXPECT_EQ(up, 1) << "Prometheus did not scrape the HTTPS target in time; its log:\n"
                   << prometheus.LogTail();
}

}  // namespace
}  // namespace exs2d::integration
