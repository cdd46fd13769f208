#include "tests/support/service_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace exs2d::testing {
namespace {

constexpr char kListeningMarker[] = "EXS2D_LISTENING ";

std::string EnvOr(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value != nullptr ? std::string(value) : fallback;
}

std::string ReadTail(const std::string& path, int max_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  if (static_cast<int>(text.size()) > max_bytes) text = text.substr(text.size() - max_bytes);
  return text;
}

}  // namespace

std::string BinaryPath(const std::string& name) {
  return absl::StrCat(EnvOr("EXS2D_BINARY_DIR", "build"), "/bin/", name);
}

std::string SourcePath(const std::string& relative) {
  return absl::StrCat(EnvOr("EXS2D_SOURCE_DIR", "."), "/", relative);
}

absl::StatusOr<std::unique_ptr<ServiceProcess>> ServiceProcess::Start(const ServiceProcessOptions& options) {
  std::unique_ptr<ServiceProcess> process(new ServiceProcess());
  process->log_path_ = options.log_path;
  if (process->log_path_.empty()) {
    char path[] = "/tmp/exs2d-service-XXXXXX.log";
    const int fd = mkstemps(path, 4);
    if (fd < 0) return absl::InternalError(absl::StrCat("mkstemps: ", std::strerror(errno)));
    close(fd);
    process->log_path_ = path;
  }
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return absl::InternalError(absl::StrCat("pipe: ", std::strerror(errno)));

  std::vector<std::string> argv_storage = {options.binary, "--port", "0"};
  argv_storage.insert(argv_storage.end(), options.args.begin(), options.args.end());
  std::vector<char*> argv;
  for (std::string& arg : argv_storage) argv.push_back(arg.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_storage = options.env;

  const pid_t pid = fork();
  if (pid < 0) return absl::InternalError(absl::StrCat("fork: ", std::strerror(errno)));
  if (pid == 0) {
    // Child: dies with the test (a test killed by its timeout must not leave servers behind).
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    // Stdout to the pipe, stderr to the log file.
    const int log_fd = open(process->log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    dup2(pipe_fds[1], STDOUT_FILENO);
    if (log_fd >= 0) dup2(log_fd, STDERR_FILENO);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    for (std::string& entry : env_storage) putenv(entry.data());
    execv(argv[0], argv.data());
    std::fprintf(stderr, "execv %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  close(pipe_fds[1]);
  process->pid_ = pid;

  // Read the child's stdout until the marker line, bounded by the start timeout.
  const absl::Time deadline = absl::Now() + options.start_timeout;
  std::string pending;
  std::ofstream log(process->log_path_, std::ios::app);
  char chunk[4096];
  while (process->port_ == 0) {
    const int64_t remaining_ms = absl::ToInt64Milliseconds(deadline - absl::Now());
    if (remaining_ms <= 0) {
      close(pipe_fds[0]);
      process->Kill();
      return absl::DeadlineExceededError(absl::StrCat(options.binary, " did not report its port within ",
                                                      absl::FormatDuration(options.start_timeout),
                                                      "; log tail:\n", ReadTail(process->log_path_, 4000)));
    }
    pollfd pfd{pipe_fds[0], POLLIN, 0};
    const int ready = poll(&pfd, 1, static_cast<int>(remaining_ms));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t n = read(pipe_fds[0], chunk, sizeof(chunk));
    if (n <= 0) {
      close(pipe_fds[0]);
      int wait_status = 0;
      waitpid(pid, &wait_status, 0);
      process->pid_ = -1;
      log.close();
      return absl::InternalError(absl::StrCat(options.binary, " exited before listening (status ",
                                              wait_status, "); log tail:\n",
                                              ReadTail(process->log_path_, 4000)));
    }
    pending.append(chunk, static_cast<size_t>(n));
    size_t newline;
    while ((newline = pending.find('\n')) != std::string::npos) {
      const std::string line = pending.substr(0, newline);
      pending.erase(0, newline + 1);
      log << line << "\n";
      if (absl::StartsWith(line, kListeningMarker)) {
        const std::string address = line.substr(std::strlen(kListeningMarker));
        const size_t colon = address.rfind(':');
        int port = 0;
        if (colon != std::string::npos && absl::SimpleAtoi(address.substr(colon + 1), &port) && port > 0) {
          process->port_ = port;
          process->address_ = absl::StrCat("127.0.0.1:", port);
        }
      }
    }
  }
  log << pending;
  log.close();
  // Keep draining stdout into the log so the child never blocks on a full pipe.
  const int read_fd = pipe_fds[0];
  const std::string log_path = process->log_path_;
  process->drain_ = std::thread([read_fd, log_path] {
    std::ofstream out(log_path, std::ios::app);
    char buffer[4096];
    ssize_t n;
    while ((n = read(read_fd, buffer, sizeof(buffer))) > 0) {
      out.write(buffer, n);
      out.flush();
    }
    close(read_fd);
  });
  return process;
}

absl::StatusOr<int> ServiceProcess::Terminate(absl::Duration timeout) {
  if (pid_ <= 0) return absl::FailedPreconditionError("process is not running");
  kill(pid_, SIGTERM);
  const absl::Time deadline = absl::Now() + timeout;
  while (absl::Now() < deadline) {
    int wait_status = 0;
    const pid_t done = waitpid(pid_, &wait_status, WNOHANG);
    if (done == pid_) {
      pid_ = -1;
      if (drain_.joinable()) drain_.join();
      return wait_status;
    }
    // Reaping a child has no notification we can block on portably here; poll at a short period.
    absl::SleepFor(absl::Milliseconds(10));
  }
  return absl::DeadlineExceededError("process did not exit after SIGTERM");
}

void ServiceProcess::Kill() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    int wait_status = 0;
    waitpid(pid_, &wait_status, 0);
    pid_ = -1;
  }
  if (drain_.joinable()) drain_.join();
}

ServiceProcess::~ServiceProcess() {
  if (pid_ > 0 && !Terminate().ok()) Kill();
  if (drain_.joinable()) drain_.join();
}

std::string ServiceProcess::log_tail(int max_bytes) const { return ReadTail(log_path_, max_bytes); }

}  // namespace exs2d::testing
