#include "services/subtask_generator/backends/vlm/test/fake_openai_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <nlohmann/json.hpp>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace exs2d::subtask::testing {
namespace {

const char* Reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 404: return "Not Found";
    case 429: return "Too Many Requests";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    default: return "Status";
  }
}

bool WriteAll(int fd, const std::string& data) {
  size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

absl::StatusOr<std::unique_ptr<FakeOpenAiServer>> FakeOpenAiServer::Start(Handler handler) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return absl::InternalError(absl::StrCat("socket: ", std::strerror(errno)));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 || ::listen(fd, 16) != 0) {
    ::close(fd);
    return absl::InternalError(absl::StrCat("bind/listen: ", std::strerror(errno)));
  }
  socklen_t length = sizeof(address);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  auto server = std::unique_ptr<FakeOpenAiServer>(new FakeOpenAiServer(fd, ntohs(address.sin_port), std::move(handler)));
  if (::pipe(server->wake_pipe_) != 0) return absl::InternalError("pipe failed");
  server->thread_ = std::thread([raw = server.get()] { raw->Serve(); });
  return server;
}

FakeOpenAiServer::FakeOpenAiServer(int listen_fd, int port, Handler handler)
    : listen_fd_(listen_fd), port_(port), handler_(std::move(handler)) {}

FakeOpenAiServer::~FakeOpenAiServer() {
  if (wake_pipe_[1] >= 0) {
    const char byte = 'x';
    (void)!::write(wake_pipe_[1], &byte, 1);
  }
  if (thread_.joinable()) thread_.join();
  for (int fd : hung_fds_) ::close(fd);
  ::close(listen_fd_);
  if (wake_pipe_[0] >= 0) ::close(wake_pipe_[0]);
  if (wake_pipe_[1] >= 0) ::close(wake_pipe_[1]);
}

std::string FakeOpenAiServer::base_url() const { return absl::StrCat("http://127.0.0.1:", port_, "/v1"); }

std::vector<FakeHttpRequest> FakeOpenAiServer::requests() const {
  absl::MutexLock lock(&mu_);
  return requests_;
}

std::string FakeOpenAiServer::CompletionBody(absl::string_view content, absl::string_view finish_reason,
                                             absl::string_view reasoning) {
  nlohmann::json message = {{"role", "assistant"}, {"content", std::string(content)}};
  if (!reasoning.empty()) message["reasoning_content"] = std::string(reasoning);
  const nlohmann::json body = {
      {"id", "chatcmpl-fake"},
      {"object", "chat.completion"},
      {"created", 0},
      {"model", "fake"},
      {"choices", {{{"index", 0}, {"message", message}, {"finish_reason", std::string(finish_reason)}}}},
      {"usage", {{"prompt_tokens", 1}, {"completion_tokens", 1}, {"total_tokens", 2}}}};
  return body.dump();
}

void FakeOpenAiServer::Serve() {
  for (;;) {
    pollfd fds[2] = {{listen_fd_, POLLIN, 0}, {wake_pipe_[0], POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (fds[1].revents != 0) return;
    if (fds[0].revents & POLLIN) {
      const int fd = ::accept(listen_fd_, nullptr, nullptr);
      if (fd >= 0) HandleConnection(fd);
    }
  }
}

void FakeOpenAiServer::HandleConnection(int fd) {
  std::string data;
  size_t header_end = std::string::npos;
  size_t content_length = 0;
  FakeHttpRequest request;
  char buffer[65536];
  for (;;) {
    // Bounded wait so that a client that never finishes its request cannot wedge the server.
    pollfd pfd = {fd, POLLIN, 0};
    if (::poll(&pfd, 1, 5000) <= 0) break;
    const ssize_t n = ::recv(fd, buffer, sizeof(buffer), 0);
    if (n <= 0) break;
    data.append(buffer, static_cast<size_t>(n));
    if (header_end == std::string::npos) {
      header_end = data.find("\r\n\r\n");
      if (header_end == std::string::npos) continue;
      std::vector<std::string> lines = absl::StrSplit(data.substr(0, header_end), "\r\n");
      std::vector<std::string> start = absl::StrSplit(lines[0], ' ');
      if (start.size() >= 2) {
        request.method = start[0];
        request.path = start[1];
      }
      for (size_t i = 1; i < lines.size(); ++i) {
        const size_t colon = lines[i].find(':');
        if (colon == std::string::npos) continue;
        request.headers[absl::AsciiStrToLower(lines[i].substr(0, colon))] =
            std::string(absl::StripAsciiWhitespace(lines[i].substr(colon + 1)));
      }
      if (auto it = request.headers.find("content-length"); it != request.headers.end()) {
        (void)absl::SimpleAtoi(it->second, &content_length);
      }
    }
    if (data.size() >= header_end + 4 + content_length) break;
  }
  if (header_end == std::string::npos) {
    ::close(fd);
    return;
  }
  request.body = data.substr(header_end + 4, content_length);
  {
    absl::MutexLock lock(&mu_);
    requests_.push_back(request);
  }
  const FakeHttpResponse response = handler_(request);
  if (response.hang) {
    hung_fds_.push_back(fd);
    return;
  }
  std::string head = absl::StrCat("HTTP/1.1 ", response.status, " ", Reason(response.status),
                                  "\r\nContent-Type: application/json\r\nContent-Length: ", response.body.size(),
                                  "\r\nConnection: close\r\n");
  for (const auto& [name, value] : response.headers) absl::StrAppend(&head, name, ": ", value, "\r\n");
  absl::StrAppend(&head, "\r\n");
  WriteAll(fd, head + response.body);
  ::shutdown(fd, SHUT_WR);
  ::close(fd);
}

}  // namespace exs2d::subtask::testing
