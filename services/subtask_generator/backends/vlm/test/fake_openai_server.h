// Test-only fake of an OpenAI-compatible model server: a small HTTP/1.1 server on POSIX sockets, bound to
// 127.0.0.1 on an ephemeral port. Each request is recorded and answered by the handler the test supplies; the
// handler is where a test checks what the client sent. One connection at a time, "Connection: close".
//
// Thread-safety: the handler runs on the server's thread; requests() may be called from any thread.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_TEST_FAKE_OPENAI_SERVER_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_TEST_FAKE_OPENAI_SERVER_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"

namespace exs2d::subtask::testing {

struct FakeHttpRequest {
  std::string method;
  std::string path;
  std::map<std::string, std::string> headers;  // Lower-case names.
  std::string body;
};

struct FakeHttpResponse {
  int status = 200;
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  // Never answer (the connection stays open until the server stops), so the client's timeout fires.
  bool hang = false;
};

class FakeOpenAiServer {
 public:
  using Handler = std::function<FakeHttpResponse(const FakeHttpRequest&)>;

  static absl::StatusOr<std::unique_ptr<FakeOpenAiServer>> Start(Handler handler);
  ~FakeOpenAiServer();

  int port() const { return port_; }
  // "http://127.0.0.1:<port>/v1".
  std::string base_url() const;
  std::vector<FakeHttpRequest> requests() const;

  // A chat-completion body whose first choice has `content` (and `reasoning` as reasoning_content when set).
  static std::string CompletionBody(absl::string_view content, absl::string_view finish_reason = "stop",
                                    absl::string_view reasoning = "");

 private:
  FakeOpenAiServer(int listen_fd, int port, Handler handler);
  void Serve();
  void HandleConnection(int fd);

  const int listen_fd_;
  const int port_;
  int wake_pipe_[2] = {-1, -1};
  Handler handler_;
  std::thread thread_;
  mutable absl::Mutex mu_;
  std::vector<FakeHttpRequest> requests_ ABSL_GUARDED_BY(mu_);
  std::vector<int> hung_fds_;  // Server thread only.
};

}  // namespace exs2d::subtask::testing

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_TEST_FAKE_OPENAI_SERVER_H_
