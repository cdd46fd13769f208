#include "tools/demos/demo_recorder.h"

#include <time.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <map>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "common/cell/workspace_bounds_of.h"
#include "common/observation/proto_observation.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/arm_gateway_conversions.h"
#include "services/arm_gateway/backend_factory.h"
#include "services/arm_gateway/backends/sim/gateway_sim_backend.h"
#include "services/arm_gateway/backends/sim/sim_cell_config.h"
#include "services/arm_gateway/backends/sim/sim_task_episode.h"
#include "sim/tasks/episode_evaluator.h"
#include "sim/tasks/task_registry.h"
#include "tools/demos/oracle_demonstrator.h"

namespace exs2d::demos {
namespace {

namespace tasks = ::exs2d::sim::tasks;
namespace sim_backend = ::exs2d::arm_gateway::sim;

struct World {
  std::unique_ptr<arm_gateway::ArmBackend> owner;
  sim_backend::GatewaySimBackend* backend = nullptr;
  std::string id;
};

absl::StatusOr<World> AdoptWorld(std::unique_ptr<arm_gateway::ArmBackend> backend, int index) {
  World world;
  world.backend = dynamic_cast<sim_backend::GatewaySimBackend*>(backend.get());
  if (world.backend == nullptr) return absl::InternalError("the sim backend factory made a non-sim world");
  world.owner = std::move(backend);
  world.id = absl::StrCat("demo-world-", index);
  return world;
}

// Bounding box of the object's boxes in its own frame.
Eigen::Vector3d SizeOf(const tasks::TaskObject& object) {
  if (object.boxes.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const tasks::GeometryBox& box : object.boxes) {
    const Eigen::Rotation2Dd yaw(box.yaw_rad);
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Eigen::Vector2d corner =
            box.center_m.head<2>() +
            yaw * Eigen::Vector2d(sx * box.half_extents_m.x(), sy * box.half_extents_m.y());
        lo.head<2>() = lo.head<2>().cwiseMin(corner);
        hi.head<2>() = hi.head<2>().cwiseMax(corner);
      }
    }
    lo.z() = std::min(lo.z(), box.center_m.z() - box.half_extents_m.z());
    hi.z() = std::max(hi.z(), box.center_m.z() + box.half_extents_m.z());
  }
  return hi - lo;
}

std::vector<TruthObject> TruthOf(const tasks::Episode& episode, const tasks::ObjectPoseMap& poses) {
  std::vector<TruthObject> truth;
  for (const tasks::TaskObject& object : episode.objects) {
    TruthObject t;
    t.id = object.id;
    t.category = object.category;
    t.color = object.color;
    t.label = object.label;
    t.description = object.description;
    t.movable = object.movable;
    auto it = poses.find(object.id);
    const tasks::ObjectPose3 pose =
        it != poses.end() ? it->second : tasks::PoseFromSe2(object.pose, object.z_m);
    t.position_m = pose.position_m;
    t.yaw_rad = tasks::YawOf(pose.orientation);
    t.size_m = SizeOf(object);
    truth.push_back(std::move(t));
  }
  return truth;
}

// CPU seconds of the whole process (every thread, the renderer's included).
double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

struct DemoRecorder::Impl {
  RecorderOptions options;
  tasks::Split split = tasks::Split::kTrain;
  cell::CellConfig cell_config;
  sim_backend::SimWorldConfig sim_config;  // The planner's view of the arms (same cell, same function).
  tasks::Workspace workspace;
  std::vector<World> worlds;

  absl::StatusOr<RecordedEpisode> RecordIn(World& world, const std::string& family, uint64_t seed);
};

DemoRecorder::DemoRecorder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DemoRecorder::~DemoRecorder() = default;

absl::StatusOr<std::unique_ptr<DemoRecorder>> DemoRecorder::Create(const RecorderOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (options.families.empty()) return absl::InvalidArgumentError("family: no family given");
  for (const std::string& family : options.families) {
    absl::StatusOr<std::unique_ptr<tasks::TaskFamily>> known = tasks::CreateTaskFamily(family);
    if (!known.ok()) return absl::InvalidArgumentError(absl::StrCat("family: ", known.status().message()));
  }
  if (options.demos_per_family < 1) {
    return absl::InvalidArgumentError(absl::StrCat("demos: ", options.demos_per_family, " (must be >= 1)"));
  }
  if (options.jobs < 1 || options.jobs > 16) {
    return absl::InvalidArgumentError(absl::StrCat("jobs: ", options.jobs, " is outside 1..16"));
  }
  if (options.max_attempts_per_family < 0) {
    return absl::InvalidArgumentError("max_attempts_per_family: must be >= 0");
  }
  absl::StatusOr<tasks::Split> split = tasks::ParseSplit(options.split);
  if (!split.ok() || options.split != tasks::SplitName(*split)) {
    return absl::InvalidArgumentError(
        absl::StrCat("split: \"", options.split, "\" is not \"train\" or \"eval\""));
  }
  if (*split == tasks::Split::kEval && !options.allow_eval_split) {
    return absl::InvalidArgumentError(
        "split: eval refused: the evaluation split holds the colours, letters and kit shapes kept out of "
        "training, and demonstrations of it would leak the benchmark's test scenes into the learned agent "
        "(pass --allow_eval_split for a deliberate exception, e.g. a check of the recorder itself)");
  }
  impl->split = *split;
  ASSIGN_OR_RETURN(impl->cell_config, cell::LoadCellConfigFile(options.cell_file));
  sim_backend::SimCellOptions cell_options;
  cell_options.color_noise_stddev = options.camera_noise_color;
  cell_options.depth_noise_stddev_m = options.camera_noise_depth_m;
  ASSIGN_OR_RETURN(impl->sim_config, sim_backend::SimWorldConfigFromCell(impl->cell_config, cell_options));
  impl->workspace = cell::BoundsOf(impl->cell_config.workspace);

  // The gateway's own construction of its sim backend (services/arm_gateway/backend_factory.cc).
  ASSIGN_OR_RETURN(std::unique_ptr<cell::CellModel> model, cell::CellModel::Create(impl->cell_config));
  arm_gateway::BackendSettings settings;
  settings.backend = "sim";
  settings.sim.camera_noise_color = options.camera_noise_color;
  settings.sim.camera_noise_depth_m = options.camera_noise_depth_m;
  ASSIGN_OR_RETURN(
      arm_gateway::CellBackends backends,
      arm_gateway::MakeCellBackends(std::shared_ptr<const cell::CellModel>(std::move(model)), settings));
  ASSIGN_OR_RETURN(World first, AdoptWorld(std::move(backends.default_world), 0));
  impl->worlds.push_back(std::move(first));
  for (int i = 1; i < options.jobs; ++i) {
    if (backends.factory == nullptr) return absl::InternalError("the sim backend has no world factory");
    ASSIGN_OR_RETURN(std::unique_ptr<arm_gateway::ArmBackend> backend, backends.factory->CreateWorld());
    ASSIGN_OR_RETURN(World world, AdoptWorld(std::move(backend), i));
    impl->worlds.push_back(std::move(world));
  }
  return std::unique_ptr<DemoRecorder>(new DemoRecorder(std::move(impl)));
}

DatasetInfo DemoRecorder::MakeDatasetInfo(const std::string& created_by) const {
  DatasetInfo info;
  info.source = DemoSource::kSimOracle;
  info.split = impl_->options.split;
  info.seed = impl_->options.seed_start;
  info.families = impl_->options.families;
  info.created_by = created_by;
  return info;
}

absl::StatusOr<RecordedEpisode> DemoRecorder::RecordEpisode(const std::string& family, uint64_t seed) {
  return impl_->RecordIn(impl_->worlds[0], family, seed);
}

absl::StatusOr<RecordedEpisode> DemoRecorder::Impl::RecordIn(World& world, const std::string& family,
                                                             uint64_t seed) {
  const absl::Time start = absl::Now();
  sim_backend::GatewaySimBackend& backend = *world.backend;
  ASSIGN_OR_RETURN(arm_gateway::EpisodeInfo info,
                   backend.ResetEpisode(family, seed, /*eval_split=*/split == tasks::Split::kEval));
  // The same generation the backend just ran (tasks::GenerateEpisode), for the oracle's targets.
  ASSIGN_OR_RETURN(tasks::Episode episode, tasks::GenerateEpisode(family, {seed, split, workspace}));
  if (episode.instruction != info.instruction || episode.subtasks.size() != info.ground_truth.size()) {
    return absl::InternalError(absl::StrCat(family, " seed ", seed,
                                            ": the regenerated episode differs from the ",
                                            "one the sim backend was reset to"));
  }
  RecordedEpisode out;
  EpisodeHeader& header = out.header;
  header.id = absl::StrFormat("%s_%06d", family, seed);
  header.family = family;
  header.seed = seed;
  header.split = std::string(tasks::SplitName(split));
  header.instruction = info.instruction;
  header.cell_id = cell_config.name;
  header.workspace = cell::BoundsOf(cell_config.workspace);

  OracleDemonstrator demonstrator(sim_config, backend.world(), episode);
  ASSIGN_OR_RETURN(arm_gateway::EpisodeScore score, backend.Evaluate());
  double reward = score.reward;
  for (size_t i = 0; i < episode.subtasks.size(); ++i) {
    const domain::Subtask& subtask = episode.subtasks[i];
    // The observation exactly as the orchestrator receives it from the gateway's Capture.
    absl::Time phase = absl::Now();
    ASSIGN_OR_RETURN(arm_gateway::CapturedFrame frame, backend.Capture());
    ASSIGN_OR_RETURN(
        common::v1::Observation proto,
        arm_gateway::ToProto(frame, common::v1::IMAGE_ENCODING_RAW_RGB8,
                             common::v1::IMAGE_ENCODING_RAW_DEPTH_F32, cell_config.name, world.id));
    DemoStep step;
    step.index = static_cast<int>(i);
    ASSIGN_OR_RETURN(step.observation, observation::Decode(proto, "observation"));
    if (i == 0) {
      header.intrinsics = step.observation.intrinsics;
      header.camera_in_world = step.observation.camera_in_world;
    }
    step.subtask = subtask;
    step.truth = TruthOf(episode, sim_backend::ObjectPoseMapOf(backend.world().ObjectStates()));
    step.reward_before = reward;
    out.capture_s += absl::ToDoubleSeconds(absl::Now() - phase);
    phase = absl::Now();
    ASSIGN_OR_RETURN(SubtaskOutcome outcome, demonstrator.RunSubtask(subtask.id));
    out.demonstrator_s += absl::ToDoubleSeconds(absl::Now() - phase);
    step.pick = {outcome.action.pick_position_m, outcome.action.pick_yaw_rad, outcome.action.object_id};
    step.place = {outcome.action.place_position_m, outcome.action.place_yaw_rad,
                  outcome.action.target_object_id};
    out.relayed_steps += outcome.relayed ? 1 : 0;
    out.problems += outcome.problems;
    ASSIGN_OR_RETURN(score, backend.Evaluate());
    reward = score.reward;
    step.reward_after = reward;
    out.steps.push_back(std::move(step));
  }
  out.final_reward = reward;
  out.success = reward >= tasks::kSuccessReward;
  out.wall_s = absl::ToDoubleSeconds(absl::Now() - start);
  return out;
}

absl::StatusOr<RecordReport> DemoRecorder::Record(DemoWriter& writer,
                                                  const std::function<void(const std::string&)>& progress) {
  const RecorderOptions& options = impl_->options;
  const absl::Time start = absl::Now();
  RecordReport report;
  const int demos = options.demos_per_family;
  const int max_attempts =
      options.max_attempts_per_family > 0 ? options.max_attempts_per_family : demos + std::max(demos, 10);
  for (const std::string& family : options.families) {
    const absl::Time family_start = absl::Now();
    const double family_cpu_start = ProcessCpuSeconds();
    FamilyReport family_report;
    family_report.family = family;
    family_report.first_seed = options.seed_start;

    // Workers take seeds in order; this thread writes the results in seed order and stops them once enough
    // episodes are recorded (at most jobs - 1 episodes are recorded in vain).
    absl::Mutex mutex;
    absl::CondVar done;
    absl::CondVar wanted;
    int next_attempt = 0;
    int consumed = 0;    // Attempts this thread has taken the results of.
    int needed = demos;  // Episodes still to record.
    bool stop = false;
    std::map<int, absl::StatusOr<RecordedEpisode>> results;
    auto worker = [&](World& world) {
      while (true) {
        int attempt = 0;
        {
          absl::MutexLock lock(&mutex);
          // No more attempts in flight than episodes still needed: with every episode a success, nothing is
          // recorded in vain.
          while (!stop && next_attempt < max_attempts && next_attempt >= consumed + needed)
            wanted.Wait(&mutex);
          if (stop || next_attempt >= max_attempts) return;
          attempt = next_attempt++;
        }
        absl::StatusOr<RecordedEpisode> result = impl_->RecordIn(world, family, options.seed_start + attempt);
        absl::MutexLock lock(&mutex);
        results.emplace(attempt, std::move(result));
        done.SignalAll();
      }
    };
    std::vector<std::thread> threads;
    for (World& world : impl_->worlds) threads.emplace_back(worker, std::ref(world));

    absl::Status failure;
    for (int attempt = 0; attempt < max_attempts && family_report.recorded < demos; ++attempt) {
      absl::StatusOr<RecordedEpisode> result = absl::UnknownError("unset");
      {
        absl::MutexLock lock(&mutex);
        while (results.count(attempt) == 0) done.Wait(&mutex);
        auto it = results.find(attempt);
        result = std::move(it->second);
        results.erase(it);
        consumed = attempt + 1;
        if (result.ok() && result->success) --needed;
        wanted.SignalAll();
      }
      const uint64_t seed = options.seed_start + attempt;
      family_report.last_seed = seed;
      if (!result.ok()) {
        failure = absl::Status(result.status().code(),
                               absl::StrCat(family, " seed ", seed, ": ", result.status().message()));
        break;
      }
      if (!result->success) {
        ++family_report.skipped;
        family_report.skipped_seeds.push_back(seed);
        progress(
            absl::StrFormat("[%s] seed %d: SKIPPED, oracle replay reward %.3f < %.2f (%d steps, %.2f s)%s%s",
                            family, seed, result->final_reward, tasks::kSuccessReward, result->steps.size(),
                            result->wall_s, result->problems.empty() ? "" : ": ", result->problems));
        continue;
      }
      const absl::Time write_start = absl::Now();
      absl::Status written = writer.BeginEpisode(result->header);
      for (size_t i = 0; written.ok() && i < result->steps.size(); ++i)
        written = writer.AddStep(result->steps[i]);
      if (written.ok()) written = writer.EndEpisode();
      if (!written.ok()) {
        failure = written;
        break;
      }
      ++family_report.recorded;
      family_report.steps += static_cast<int64_t>(result->steps.size());
      family_report.episode_wall_s += result->wall_s;
      family_report.capture_s += result->capture_s;
      family_report.demonstrator_s += result->demonstrator_s;
      family_report.write_s += absl::ToDoubleSeconds(absl::Now() - write_start);
      progress(absl::StrFormat(
          "[%s %d/%d] seed %d: %d steps, reward %.3f, %.2f s%s", family, family_report.recorded, demos, seed,
          result->steps.size(), result->final_reward, result->wall_s,
          result->relayed_steps > 0 ? absl::StrCat(", ", result->relayed_steps, " handed over")
                                    : std::string()));
    }
    {
      absl::MutexLock lock(&mutex);
      stop = true;
      wanted.SignalAll();
    }
    for (std::thread& thread : threads) thread.join();
    if (!failure.ok()) return failure;
    family_report.wall_s = absl::ToDoubleSeconds(absl::Now() - family_start);
    family_report.cpu_s = ProcessCpuSeconds() - family_cpu_start;
    report.families.push_back(std::move(family_report));
  }
  report.wall_s = absl::ToDoubleSeconds(absl::Now() - start);
  return report;
}

}  // namespace exs2d::demos
