#include "common/metrics/metrics_http_server.h"

#include <httplib.h>
#include <sys/socket.h>

#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/metrics/text_format.h"

namespace exs2d::metrics {
namespace {

constexpr int kWorkerThreads = 2;

std::map<std::string, std::string> QueryOf(const httplib::Request& request) {
  std::map<std::string, std::string> query;
  for (const auto& [key, value] : request.params) query.emplace(key, value);  // first value of a repeated key
  return query;
}

}  // namespace

absl::StatusOr<std::unique_ptr<MetricsHttpServer>> MetricsHttpServer::Start(const MetricRegistry* registry,
                                                                            MetricsHttpOptions options) {
  const std::string& host = options.host;
  const int port = options.port;
  const MetricsTls& tls = options.tls;
  if (port < 0 || port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat("metrics port: expected [0, 65535], got ", port));
  }
  if (registry == nullptr) return absl::InvalidArgumentError("metrics server: no registry");
  std::unique_ptr<MetricsHttpServer> server(new MetricsHttpServer());
  server->host_ = host;
  if (tls.enabled()) {
    auto https = std::make_unique<httplib::SSLServer>(tls.cert_file.c_str(), tls.key_file.c_str());
    if (!https->is_valid()) {
      return absl::InvalidArgumentError(absl::StrCat("metrics server: cannot load the TLS certificate ",
                                                     tls.cert_file, " with the key ", tls.key_file));
    }
    server->server_ = std::move(https);
    server->tls_ = true;
  } else {
    server->server_ = std::make_unique<httplib::Server>();
  }
  httplib::Server& http = *server->server_;
  http.new_task_queue = [] { return new httplib::ThreadPool(kWorkerThreads); };
  // httplib's default also sets SO_REUSEPORT, which would let a second process share the port silently.
  http.set_socket_options([](socket_t socket) {
    const int yes = 1;
    setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  if (options.authorize) {
    http.set_pre_routing_handler([authorize = std::move(options.authorize)](const httplib::Request& request,
                                                                            httplib::Response& response) {
      if (authorize(request.get_header_value("Authorization")))
        return httplib::Server::HandlerResponse::Unhandled;
      response.status = 401;
      response.set_header("WWW-Authenticate", R"(Basic realm="exs2d", charset="UTF-8")");
      response.set_content(
          "401 unauthorized: this port needs the metrics token (server.metrics_auth.token_file)\n",
          "text/plain; charset=utf-8");
      return httplib::Server::HandlerResponse::Handled;
    });
  }
  http.set_read_timeout(5, 0);
  http.set_write_timeout(5, 0);
  http.Get("/metrics", [registry](const httplib::Request&, httplib::Response& response) {
    response.set_content(registry->Render(), kExpositionContentType);
  });
  for (auto& [path, handler] : options.routes) {
    http.Get(path, [handler = std::move(handler)](const httplib::Request& request, httplib::Response& response) {
      HttpReply reply = handler(QueryOf(request));
      response.status = reply.status;
      response.set_content(reply.body, reply.content_type.c_str());
    });
  }
  if (port == 0) {
    server->port_ = http.bind_to_any_port(host);
    if (server->port_ <= 0) server->port_ = 0;
  } else if (http.bind_to_port(host, port)) {
    server->port_ = port;
  }
  if (server->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("metrics server: cannot listen on ", host, ":", port, " (address in use or not local?)"));
  }
  server->thread_ = std::thread([&http] { http.listen_after_bind(); });
  // stop() is a no-op until the accept loop runs: wait for it, so that Stop never waits on a loop that starts
  // after it.
  while (!http.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return server;
}

MetricsHttpServer::~MetricsHttpServer() { Stop(); }

std::string MetricsHttpServer::address() const {
  std::string host = host_;
  if (host == "0.0.0.0" || host.empty()) host = "127.0.0.1";
  if (host == "::" || host == "[::]") host = "[::1]";
  if (host.find(':') != std::string::npos && host.front() != '[') host = absl::StrCat("[", host, "]");
  return absl::StrCat(host, ":", port_);
}

void MetricsHttpServer::Stop() {
  std::lock_guard<std::mutex> lock(stop_mutex_);
  if (server_ == nullptr) return;
  server_->stop();
  if (thread_.joinable()) thread_.join();
  server_.reset();
}

}  // namespace exs2d::metrics
