#include "common/server/shutdown_signal.h"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"

namespace exs2d {
namespace {

std::atomic<bool> g_installed{false};

sigset_t ShutdownSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

}  // namespace

absl::StatusOr<std::unique_ptr<ShutdownSignal>> ShutdownSignal::Install() {
  if (g_installed.exchange(true)) {
    return absl::FailedPreconditionError("shutdown signal: already installed in this process");
  }
  const sigset_t set = ShutdownSignals();
  if (const int error = pthread_sigmask(SIG_BLOCK, &set, nullptr); error != 0) {
    g_installed = false;
    return absl::InternalError(absl::StrCat("shutdown signal: pthread_sigmask: ", std::strerror(error)));
  }
  std::unique_ptr<ShutdownSignal> signal(new ShutdownSignal());
  signal->watcher_ = std::thread([raw = signal.get()] { raw->WatchSignals(); });
  return signal;
}

ShutdownSignal::~ShutdownSignal() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  // SIGTERM is blocked in the watcher, so this one stays pending for it and its sigwait returns.
  pthread_kill(watcher_.native_handle(), SIGTERM);
  watcher_.join();
  g_installed = false;
}

void ShutdownSignal::WatchSignals() {
  const sigset_t set = ShutdownSignals();
  for (;;) {
    int signal_number = 0;
    if (sigwait(&set, &signal_number) != 0) continue;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stopping_) return;
    }
    Fire(signal_number);
  }
}

void ShutdownSignal::Fire(int signal_number) {
  std::lock_guard<std::mutex> lock(mu_);
  if (fired_) return;  // the first reason wins; a second SIGTERM does not restart anything
  fired_ = true;
  signal_number_ = signal_number;
  fired_cv_.notify_all();
}

void ShutdownSignal::Trigger() { Fire(0); }

int ShutdownSignal::Wait() {
  std::unique_lock<std::mutex> lock(mu_);
  fired_cv_.wait(lock, [&] { return fired_; });
  return signal_number_;
}

int ShutdownSignal::WaitFor(absl::Duration timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  if (!fired_cv_.wait_for(lock, absl::ToChronoNanoseconds(timeout), [&] { return fired_; })) return -1;
  return signal_number_;
}

}  // namespace exs2d
