// Starts a service binary as a child process for cross-service tests (contract, integration) and stops it.
//
// The child is started with `--port 0` and its other arguments; every ExS2D server prints one line
//   EXS2D_LISTENING <address>:<port>
// on stdout once it is bound, which Start() waits for (bounded by a timeout), so tests need no fixed ports and
// no sleeps. The rest of the child's output goes to a log file whose tail is returned by log_tail() for
// failure messages. Servers bind to loopback only (the test passes --host 127.0.0.1 where needed).
//
// Thread-safety: one owner; not thread-safe.
#ifndef EXS2D_TESTS_SUPPORT_SERVICE_PROCESS_H_
#define EXS2D_TESTS_SUPPORT_SERVICE_PROCESS_H_

#include <sys/types.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace exs2d::testing {

struct ServiceProcessOptions {
  std::string binary;                 // Absolute path.
  std::vector<std::string> args;      // Extra arguments (e.g. --config path).
  std::vector<std::string> env;       // Extra KEY=VALUE entries.
  absl::Duration start_timeout = absl::Seconds(30);
  std::string log_path;               // Where the child's output goes; a temp file when empty.
};

class ServiceProcess final {
 public:
  // Starts the child and waits for its EXS2D_LISTENING line. DEADLINE_EXCEEDED if it does not come in time,
  // INTERNAL if the child exits first (with the log tail in the message).
  static absl::StatusOr<std::unique_ptr<ServiceProcess>> Start(const ServiceProcessOptions& options);
  ~ServiceProcess();  // Stops the child (SIGTERM, then SIGKILL after 10 s).

  ServiceProcess(const ServiceProcess&) = delete;
  ServiceProcess& operator=(const ServiceProcess&) = delete;

  // "127.0.0.1:<port>".
  const std::string& address() const { return address_; }
  int port() const { return port_; }
  pid_t pid() const { return pid_; }

  // Sends SIGTERM and waits up to `timeout`; returns the exit status (as from waitpid) or DEADLINE_EXCEEDED.
  absl::StatusOr<int> Terminate(absl::Duration timeout = absl::Seconds(10));
  // SIGKILL and reap.
  void Kill();
  bool running() const { return pid_ > 0; }
  std::string log_tail(int max_bytes = 4000) const;

 private:
  ServiceProcess() = default;

  pid_t pid_ = -1;
  int port_ = 0;
  std::string address_;
  std::string log_path_;
  std::thread drain_;
};

// Path of a built binary: $EXS2D_BINARY_DIR/bin/<name>.
std::string BinaryPath(const std::string& name);
// Path of a source file: $EXS2D_SOURCE_DIR/<relative>.
std::string SourcePath(const std::string& relative);

}  // namespace exs2d::testing

#endif  // EXS2D_TESTS_SUPPORT_SERVICE_PROCESS_H_
