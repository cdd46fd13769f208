// exs2d_health_probe: one grpc.health.v1.Health/Check call, for container healthchecks and tools/stack.sh.
//
//   exs2d_health_probe --addr=host:port [--service=name] [--timeout_s=2]
//                      [--tls_ca=ca.pem [--tls_cert=client.pem --tls_key=client.key] [--tls_server_name=n]]
//
// Exit codes (printed reason on stderr, the serving status on stdout):
//   0  the server answered SERVING for the service ("" = the whole server)
//   1  the server answered, but not SERVING (NOT_SERVING, UNKNOWN, or NOT_FOUND for a name it does not know)
//   2  no answer: nothing listening, TLS handshake refused, deadline passed, any other RPC error
//   3  bad command line or unreadable PEM file
// Docker reserves exit code 2 for healthchecks, so compose wraps the probe in `|| exit 1`.
//
// Health never needs a bearer token (common/server), so the probe has no token flag. With mutual TLS
// (server.tls.require_client_cert) pass a client certificate, or probe a plaintext sidecar port instead.
//
// Deliberately free of Abseil and project libraries: only gRPC and the generated health stub, so it is
// cheap to copy into every runtime image.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "grpc/health/v1/health.grpc.pb.h"

namespace {

constexpr int kServing = 0;
constexpr int kNotServing = 1;
constexpr int kNoAnswer = 2;
constexpr int kUsage = 3;

constexpr char kUsageText[] =
    "usage: exs2d_health_probe --addr=host:port [--service=name] [--timeout_s=2]\n"
    "                          [--tls_ca=ca.pem] [--tls_cert=client.pem --tls_key=client.key]\n"
    "                          [--tls_server_name=name]\n"
    "exit: 0 SERVING, 1 answered but not SERVING, 2 no answer, 3 bad usage\n";

struct ProbeOptions {
  std::string address;
  std::string service;
  double timeout_s = 2.0;
  std::string tls_ca;
  std::string tls_cert;
  std::string tls_key;
  std::string tls_server_name;
};

// Accepts "--name=value" and "--name value". Returns false (with `error` set) on anything else.
bool ParseArguments(int argc, char** argv, ProbeOptions* options, std::string* error) {
  for (int i = 1; i < argc; ++i) {
    std::string argument = argv[i];
    if (argument == "--help" || argument == "-h") {
      *error = "";
      return false;
    }
    if (argument.rfind("--", 0) != 0) {
      *error = "unexpected argument '" + argument + "'";
      return false;
    }
    std::string name = argument.substr(2);
    std::string value;
    const size_t equals = name.find('=');
    if (equals != std::string::npos) {
      value = name.substr(equals + 1);
      name = name.substr(0, equals);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      *error = "--" + name + " needs a value";
      return false;
    }
    if (name == "addr") {
      options->address = value;
    } else if (name == "service") {
      options->service = value;
    } else if (name == "timeout_s") {
      char* end = nullptr;
      options->timeout_s = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !(options->timeout_s > 0.0) || options->timeout_s > 3600.0) {
        *error = "--timeout_s must be a number of seconds in (0, 3600], got '" + value + "'";
        return false;
      }
    } else if (name == "tls_ca") {
      options->tls_ca = value;
    } else if (name == "tls_cert") {
      options->tls_cert = value;
    } else if (name == "tls_key") {
      options->tls_key = value;
    } else if (name == "tls_server_name") {
      options->tls_server_name = value;
    } else {
      *error = "unknown flag --" + name;
      return false;
    }
  }
  if (options->address.empty()) {
    *error = "--addr is required";
    return false;
  }
  if (options->tls_cert.empty() != options->tls_key.empty()) {
    *error = "--tls_cert and --tls_key go together";
    return false;
  }
  if (!options->tls_cert.empty() && options->tls_ca.empty()) {
    *error = "--tls_cert needs --tls_ca";
    return false;
  }
  return true;
}

bool ReadFile(const std::string& path, std::string* contents) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return false;
  std::ostringstream buffer;
  buffer << file.rdbuf();
  *contents = buffer.str();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  ProbeOptions options;
  std::string error;
  if (!ParseArguments(argc, argv, &options, &error)) {
    if (!error.empty()) std::cerr << "exs2d_health_probe: " << error << "\n";
    std::cerr << kUsageText;
    return error.empty() ? kServing : kUsage;
  }

  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  grpc::ChannelArguments channel_arguments;
  if (!options.tls_ca.empty()) {
    grpc::SslCredentialsOptions ssl;
    if (!ReadFile(options.tls_ca, &ssl.pem_root_certs)) {
      std::cerr << "exs2d_health_probe: cannot read --tls_ca " << options.tls_ca << "\n";
      return kUsage;
    }
    if (!options.tls_cert.empty() && (!ReadFile(options.tls_cert, &ssl.pem_cert_chain) ||
                                      !ReadFile(options.tls_key, &ssl.pem_private_key))) {
      std::cerr << "exs2d_health_probe: cannot read --tls_cert/--tls_key\n";
      return kUsage;
    }
    credentials = grpc::SslCredentials(ssl);
    if (!options.tls_server_name.empty()) {
      channel_arguments.SetSslTargetNameOverride(options.tls_server_name);
    }
  }
  std::shared_ptr<grpc::Channel> channel =
      grpc::CreateCustomChannel(options.address, credentials, channel_arguments);
  std::unique_ptr<grpc::health::v1::Health::Stub> stub = grpc::health::v1::Health::NewStub(channel);

  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::microseconds(static_cast<int64_t>(options.timeout_s * 1e6)));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(options.service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);

  if (status.error_code() == grpc::StatusCode::NOT_FOUND) {
    std::cout << "SERVICE_UNKNOWN\n";
    std::cerr << "exs2d_health_probe: " << options.address << " does not know service '" << options.service
              << "'\n";
    return kNotServing;
  }
  if (!status.ok()) {
    std::cerr << "exs2d_health_probe: no answer from " << options.address << ": code "
              << static_cast<int>(status.error_code()) << ": " << status.error_message() << "\n";
    return kNoAnswer;
  }
  std::cout << grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status()) << "\n";
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? kServing : kNotServing;
}
