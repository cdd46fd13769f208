// SIGTERM/SIGINT handling without code in a signal handler: Install() blocks both signals in the calling
// thread and starts one thread that sigwait()s for them. Call it first thing in main, before any other thread
// (gRPC's included) exists, so every thread inherits the blocked mask and the signal can only be taken by
// sigwait.
//
//   int main(int argc, char** argv) {
//     absl::StatusOr<std::unique_ptr<ShutdownSignal>> signal = ShutdownSignal::Install();
//     ...build config, backend, ServerRunner...
//     runner->RunUntilSignal(**signal);   // returns after a graceful shutdown
//   }
//
// One instance at a time per process (FAILED_PRECONDITION otherwise). The signals stay blocked after the
// instance is destroyed: a late SIGTERM must not kill a process that is already shutting down.
//
// Thread-safety: Wait, WaitFor, Trigger and received_signal are thread-safe.
#ifndef EXS2D_COMMON_SERVER_SHUTDOWN_SIGNAL_H_
#define EXS2D_COMMON_SERVER_SHUTDOWN_SIGNAL_H_

#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace exs2d {

class ShutdownSignal final {
 public:
  static absl::StatusOr<std::unique_ptr<ShutdownSignal>> Install();
  ~ShutdownSignal();

  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  // Blocks until SIGTERM or SIGINT arrives or Trigger() is called; returns the signal number (0 for Trigger).
  int Wait();
  // Like Wait, but gives up after `timeout` and returns -1.
  int WaitFor(absl::Duration timeout);
  // Requests shutdown from inside the program (tests, an admin RPC...).
  void Trigger();

 private:
  ShutdownSignal() = default;
  void WatchSignals();
  void Fire(int signal_number);

  std::mutex mu_;
  std::condition_variable fired_cv_;
  bool fired_ = false;     // guarded by mu_
  int signal_number_ = 0;  // guarded by mu_
  bool stopping_ = false;  // guarded by mu_; the destructor woke the watcher
  std::thread watcher_;
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVER_SHUTDOWN_SIGNAL_H_
