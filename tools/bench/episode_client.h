// Runs one benchmark episode through the public API: one ExecuteTask call with sim_episode {family, seed,
// split} and the options of the episode's configuration, reading the event stream to its TaskFinished. The
// orchestrator runs every simulated episode in its own MuJoCo world, so several calls may run at once. This
// is the only file of the bench that touches generated protobuf types.
//
// Thread-safety: Run() may be called from many threads at once (gRPC stubs are thread-safe). A failed call is
// not an error of Run(): it is recorded in the returned EpisodeRecord (finished false, error set), so one bad
// episode does not end a run. Create returns INVALID_ARGUMENT for an empty address or a non-positive
// deadline.
#ifndef EXS2D_TOOLS_BENCH_EPISODE_CLIENT_H_
#define EXS2D_TOOLS_BENCH_EPISODE_CLIENT_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "tools/bench/bench_runner.h"
#include "tools/bench/episode_record.h"

namespace exs2d::bench {

class EpisodeClient final {
 public:
  struct Options {
    std::string address;            // Orchestrator host:port.
    double deadline_s = 300.0;      // TaskOptions.deadline_s; the call's own deadline adds a 30 s margin.
    uint32_t max_rounds = 0;        // TaskOptions.max_rounds; 0 = the episode's or the server's limit.
    uint32_t max_retries = 0;       // TaskOptions.max_retries_per_subtask; 0 = server default.
    std::string request_id_prefix;  // client_request_id = prefix + config + family + seed (unique per run).
  };

  static absl::StatusOr<std::unique_ptr<EpisodeClient>> Create(Options options);
  ~EpisodeClient();

  EpisodeRecord Run(const EpisodeSpec& spec) const;

 private:
  struct Impl;
  explicit EpisodeClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_EPISODE_CLIENT_H_
