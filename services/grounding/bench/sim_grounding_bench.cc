// Grounding accuracy and GroundSubtask latency on the MuJoCo renders the system actually sees, for the
// classical backend (issue 4 point 11) or the learned one (--backend learned --model FILE, with any
// --mask_mode: the paper's SA-Map ablation measured offline).
//
// For every (family, split, seed): the arm gateway's simulation library builds the default cell and resets
// it to the family's episode; the cell camera renders the RGB-D observation (the capture the gateway
// serves); the classical grounder runs DescribeScene and then GroundSubtask on every ground-truth subtask of
// the episode's DAG, in level order, with the episode's instruction and without the simulator's ids. Only
// the scorer reads the simulator's ground truth (SimGroundingScorer: pick inside the true object's footprint;
// place within the family's tolerance, docs/architecture.md §5). Between subtasks, a right answer is executed
// for real by the nearer arm (top-down suction pick-and-place in MuJoCo, then settling), so later renders
// show what the real cell would: pieces a few millimetres off, blocks nudged, stacks slightly skewed
// (--execute teleport moves the object exactly instead). A wrong answer is not executed: the object is
// teleported to its ground-truth target, so one failure does not cascade.
//
// Output: <out_dir>/sim_accuracy.json (per split, per family: counts, rates, failures with reasons) and a
// table on stdout. With --dump_dir, the colour render and heightmap colormap of every failed subtask are
// written as PNG for inspection.
//
// Usage: exs2d_grounding_sim_bench [--seeds N] [--first_seed S] [--splits train,eval] [--families a,b]
//                                  [--threads T] [--out_dir DIR] [--dump_dir DIR] [--color_noise S]
//                                  [--depth_noise_m S] [--execute physics|teleport]
//                                  [--verbose 0|1] [--backend classical|learned] [--model FILE]
//                                  [--mask_mode adaptive|fixed|none] [--out_name sim_accuracy.json]
//                                  [--diagnose 0|1|all]   (each failure's pick offset, place stream
//                                                      argmax, target centre and mask box, turn against
//                                                      the truth's: Diagnose; `all` records every
//                                                      subtask's, right ones too, under "diagnosed")
// Exit status 0 when every family and split meets the targets (pick >= 99%, place >= 98%), 2 otherwise.
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/domain/subtask.h"
#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/backends/learned/learned_grounder.h"
#include "services/grounding/perception/heightmap.h"
#include "services/grounding/test/sim_grounding_scorer.h"
#include "services/grounding/test/sim_scene.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/episode_evaluator.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::grounding {
namespace {

namespace tasks = ::exs2d::sim::tasks;

constexpr double kPickTarget = 0.99;
constexpr double kPlaceTarget = 0.98;
constexpr int kMaxRetries = 2;  // Re-groundings of a subtask whose executed object missed its goal.

struct Failure {
  int seed = 0;
  std::string subtask_id;
  std::string text;
  bool pick_ok = false;
  bool place_ok = false;
  std::string reason;
  nlohmann::json diagnosis;  // --diagnose 1: where the answer's parts came from (Diagnose).
};

struct Tally {
  int scenes = 0;
  int subtasks = 0;
  int pick_ok = 0;
  int place_ok = 0;
  int grounding_errors = 0;
  int describe_errors = 0;
  int executed = 0;           // Right answers executed by an arm in physics.
  int executed_in_goal = 0;   // ... after which the object met its goal in the settled world.
  int execution_fallbacks = 0;  // Right answers no arm could execute (teleported instead).
  int retries = 0;            // Re-groundings after an execution that missed the goal.
  int retry_pick_ok = 0;
  int retry_place_ok = 0;
  std::vector<double> ground_ms;  // GroundSubtask wall time of every call.
  std::vector<Failure> failures;
  std::vector<nlohmann::json> diagnosed;  // --diagnose all: every subtask's Diagnose, right or wrong.
};

struct Job {
  std::string family;
  tasks::Split split;
  int seed;
};

struct Options {
  int seeds = 50;
  int first_seed = 0;
  std::vector<tasks::Split> splits = {tasks::Split::kTrain, tasks::Split::kEval};
  std::vector<std::string> families = tasks::TaskFamilyNames();
  int threads = 2;
  std::string out_dir = "services/grounding/bench/results";
  std::string dump_dir;
  bool verbose = false;  // Print every DescribeScene's object ids.
  bool physics = true;  // --execute physics: right answers are executed by an arm; teleport: moved exactly.
  testing::SimSceneOptions scene;
  std::string backend = "classical";
  std::string model_path;  // --backend learned.
  MaskMode mask_mode = MaskMode::kAdaptive;
  std::string out_name = "sim_accuracy.json";
  bool diagnose = false;      // Record Diagnose's figures with every failure (asks for the affordance maps).
  bool diagnose_all = false;  // ... and with every right answer too (Tally::diagnosed).
};

std::vector<int> LevelOrder(const std::vector<domain::Subtask>& subtasks) {
  std::vector<int> order;
  auto levels = domain::ComputeLevels(subtasks);
  if (!levels.ok()) return order;
  for (const auto& level : *levels) {
    for (const std::string& id : level) {
      for (size_t i = 0; i < subtasks.size(); ++i) {
        if (subtasks[i].id == id) order.push_back(static_cast<int>(i));
      }
    }
  }
  return order;
}

void Dump(const Options& options, const ClassicalGrounder& grounder, const Job& job, const std::string& subtask_id,
          const Observation& obs, const WorkspaceBounds& workspace) {
  if (options.dump_dir.empty()) return;
  std::filesystem::create_directories(options.dump_dir);
  const std::string stem = absl::StrCat(options.dump_dir, "/", job.family, "_", tasks::SplitName(job.split), "_",
                                        job.seed, "_", subtask_id);
  cv::Mat bgr;
  cv::cvtColor(obs.color_rgb8, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(stem + "_rgb.png", bgr);
  auto scene = grounder.ParseScene(obs, workspace);
  if (scene.ok()) {
    cv::Mat map;
    cv::cvtColor((*scene)->heightmap.color, map, cv::COLOR_RGB2BGR);
    cv::resize(map, map, cv::Size(), 3, 3, cv::INTER_NEAREST);
    cv::imwrite(stem + "_heightmap.png", map);
  }
}

double Degrees(double rad) { return rad * 180.0 / M_PI; }

Eigen::Vector2d MaskCentroid(const cv::Mat& mask, const HeightmapGeometry& geometry) {
  const cv::Moments m = cv::moments(mask, /*binaryImage=*/true);
  return geometry.PixelCenterToWorld(m.m01 / m.m00, m.m10 / m.m00, 0.0).head<2>();
}

// Where a failed answer's parts came from, in world metres (heightmap frame): the pick point and the picked
// object's true centre (their offset is carried rigidly to the place), the place point the grounder returned
// and the place stream's own argmax before any decoding step moved it (the place affordance map's best
// cell), the target's true centre and the target mask's bounding box (the detection stage's extent of it),
// and where the object's centre ends up relative to the target's centre.
//
// The turn and the rigid carry (every figure in the heightmap's world frame): the chosen turn
// (place yaw - pick yaw) and the truth's (the target's yaw - the object's yaw, nearest modulo the object's
// symmetry), the turn error modulo that symmetry; the tool place that would put the object's origin on the
// truth's target with the chosen turn (target - R(turn) (origin - pick)) and with the true turn, and how far
// the reported place is from each; where the origin would end with the true turn at the reported place;
// the detection masks' centroids against the object's origin and the target's centre (the SA-Map masks'
// own offset).
nlohmann::json Diagnose(const tasks::Episode& episode, const tasks::ObjectPoseMap& before,
                        const tasks::PlaceTarget& truth, const GroundingResult& result,
                        const testing::SubtaskScore& score, const HeightmapGeometry& geometry) {
  auto xy = [](const Eigen::Vector2d& p) { return nlohmann::json::array({p.x(), p.y()}); };
  nlohmann::json d;
  const Eigen::Vector2d pick = result.pick.position_m.head<2>(), place = result.place.position_m.head<2>();
  d["pick"] = xy(pick);
  d["place"] = xy(place);
  const double turn = std::remainder(result.place.yaw_rad - result.pick.yaw_rad, 2.0 * M_PI);
  d["turn_deg"] = Degrees(turn);
  if (auto it = before.find(truth.object_id); it != before.end()) {
    const Eigen::Vector2d centre = it->second.position_m.head<2>();
    d["object_centre"] = xy(centre);
    d["pick_offset_m"] = (centre - pick).norm();
    d["pick_offset_xy_m"] = xy(centre - pick);
    const tasks::TaskObject* object = tasks::FindObject(episode, truth.object_id);
    const double symmetry =
        object != nullptr && object->yaw_symmetry_rad > 0.0 ? object->yaw_symmetry_rad : 2.0 * M_PI;
    const double yaw = tasks::YawOf(it->second.orientation);
    const double true_turn = std::remainder(truth.pose.yaw_rad - yaw, symmetry);
    const Eigen::Vector2d target(truth.pose.x_m, truth.pose.y_m);
    d["object_yaw_deg"] = Degrees(yaw);
    d["yaw_symmetry_deg"] = Degrees(symmetry);
    d["true_turn_deg"] = Degrees(true_turn);
    d["turn_error_deg"] = Degrees(std::abs(std::remainder(turn - true_turn, symmetry)));
    d["truth_target"] = xy(target);
    const Eigen::Vector2d for_chosen_turn = target - Eigen::Rotation2Dd(turn) * (centre - pick);
    const Eigen::Vector2d for_true_turn = target - Eigen::Rotation2Dd(true_turn) * (centre - pick);
    d["place_for_origin_on_target_chosen_turn"] = xy(for_chosen_turn);
    d["place_to_place_for_chosen_turn_m"] = (place - for_chosen_turn).norm();
    d["place_to_place_for_true_turn_m"] = (place - for_true_turn).norm();
    d["moved_centre_to_truth_with_true_turn_m"] =
        (place + Eigen::Rotation2Dd(true_turn) * (centre - pick) - target).norm();
    d["moved_centre_to_truth_m"] =
        (Eigen::Vector2d(score.moved_pose.x_m, score.moved_pose.y_m) - target).norm();
    if (!result.pick_mask.empty() && cv::countNonZero(result.pick_mask) > 0 &&
        static_cast<size_t>(cv::countNonZero(result.pick_mask)) < result.pick_mask.total()) {
      const Eigen::Vector2d c = MaskCentroid(result.pick_mask, geometry);
      d["pick_mask_centroid"] = xy(c);
      d["pick_mask_centroid_to_object_centre_m"] = (centre - c).norm();
      d["pick_to_pick_mask_centroid_m"] = (c - pick).norm();
    }
    if (!result.place_mask.empty() && cv::countNonZero(result.place_mask) > 0 &&
        static_cast<size_t>(cv::countNonZero(result.place_mask)) < result.place_mask.total()) {
      const Eigen::Vector2d c = MaskCentroid(result.place_mask, geometry);
      d["target_mask_centroid"] = xy(c);
      d["target_mask_centroid_to_truth_m"] = (target - c).norm();
    }
  }
  const Eigen::Vector2d moved(score.moved_pose.x_m, score.moved_pose.y_m);
  d["moved_centre"] = xy(moved);
  if (!result.place_affordance.empty()) {
    cv::Point best;
    cv::minMaxLoc(result.place_affordance, nullptr, nullptr, nullptr, &best);
    const Eigen::Vector3d fcn = geometry.PixelCenterToWorld(best.y, best.x, 0.0);
    d["place_stream_argmax"] = xy(fcn.head<2>());
    d["place_moved_by_decoding_m"] = (fcn.head<2>() - place).norm();
  }
  for (const tasks::Goal& goal : episode.goals) {
    if (std::find(goal.object_ids.begin(), goal.object_ids.end(), truth.object_id) == goal.object_ids.end() ||
        goal.target_ids.empty()) {
      continue;
    }
    if (auto it = before.find(goal.target_ids[0]); it != before.end()) {
      const Eigen::Vector2d target = it->second.position_m.head<2>();
      d["target"] = goal.target_ids[0];
      d["target_centre"] = xy(target);
      d["place_to_target_centre_m"] = (place - target).norm();
      d["moved_centre_to_target_centre_m"] = (moved - target).norm();
    }
    break;
  }
  if (!result.place_mask.empty() && cv::countNonZero(result.place_mask) > 0) {
    const cv::Rect box = cv::boundingRect(result.place_mask);
    const Eigen::Vector3d lo = geometry.PixelCenterToWorld(box.y, box.x, 0.0);
    const Eigen::Vector3d hi =
        geometry.PixelCenterToWorld(box.y + box.height - 1, box.x + box.width - 1, 0.0);
    d["target_mask_box"] = {xy(lo.head<2>()), xy(hi.head<2>())};
    d["target_mask_px"] = cv::countNonZero(result.place_mask);
  }
  return d;
}

// Runs one episode: every subtask of the DAG grounded on a fresh render and scored.
void RunEpisode(const Options& options, const Grounder& grounder, const ClassicalGrounder& classical,
                testing::SimScene& scene, const Job& job, Tally& tally, std::mutex& dump_mu) {
  auto episode_or = scene.Reset(job.family, static_cast<uint64_t>(job.seed), job.split);
  if (!episode_or.ok()) {
    tally.failures.push_back(
        {job.seed, "", "", false, false, absl::StrCat("reset: ", episode_or.status().ToString()), {}});
    return;
  }
  const tasks::Episode& episode = *episode_or;
  ++tally.scenes;
  for (int index : LevelOrder(episode.subtasks)) {
    const domain::Subtask& subtask = episode.subtasks[index];
    const tasks::PlaceTarget& truth = episode.targets[index];
    // As the orchestrator does: an executed subtask whose object is not at its goal afterwards is grounded
    // again on the new observation (the piece now partly covers its hole, the block sits off the stack).
    for (int attempt = 0; attempt <= kMaxRetries; ++attempt) {
      const bool retry = attempt > 0;
      ++(retry ? tally.retries : tally.subtasks);
      const std::string label = retry ? absl::StrCat(subtask.id, " retry ", attempt) : subtask.id;
      auto obs = scene.Capture();
      if (!obs.ok()) {
        ++tally.grounding_errors;
        tally.failures.push_back({job.seed, label, subtask.text, false, false, obs.status().ToString(), {}});
        break;
      }
      auto described = grounder.DescribeScene(*obs, scene.workspace(), absl::InfiniteFuture());
      if (!described.ok()) ++tally.describe_errors;
      if (options.verbose && described.ok()) {
        std::string ids;
        for (const domain::SceneObject& o : described->scene.objects) absl::StrAppend(&ids, " ", o.id);
        std::printf("%s %s %d %s: %s\n", job.family.c_str(), std::string(tasks::SplitName(job.split)).c_str(),
                    job.seed, label.c_str(), ids.c_str());
      }
      GroundSubtaskRequest request;
      request.observation = *obs;
      request.workspace = scene.workspace();
      request.subtask = subtask;
      request.subtask.pick.object_id.clear();  // The simulator's ids: grounding works from pixels.
      request.subtask.target.object_id.clear();
      request.instruction = episode.instruction;
      request.mask_mode = options.mask_mode;
      if (options.diagnose) {
        request.want_affordance_maps = true;
        request.affordance_downsample = 1;
      }
      const auto ground_start = std::chrono::steady_clock::now();
      auto result = grounder.GroundSubtask(request);
      tally.ground_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - ground_start).count());
      const tasks::ObjectPoseMap poses = scene.Poses();
      testing::SubtaskScore score;
      if (result.ok()) {
        score = testing::ScoreGrounding(episode, poses, truth, *result);
      } else {
        ++tally.grounding_errors;
        score.reason = result.status().ToString();
      }
      (retry ? tally.retry_pick_ok : tally.pick_ok) += score.pick_ok;
      (retry ? tally.retry_place_ok : tally.place_ok) += score.place_ok;
      if (options.diagnose_all && result.ok()) {
        auto parsed = classical.ParseScene(*obs, scene.workspace());
        if (parsed.ok()) {
          nlohmann::json d = Diagnose(episode, poses, truth, *result, score, (*parsed)->heightmap.geometry);
          d["seed"] = job.seed;
          d["subtask"] = label;
          d["text"] = subtask.text;
          d["pick_ok"] = score.pick_ok;
          d["place_ok"] = score.place_ok;
          tally.diagnosed.push_back(std::move(d));
        }
      }
      if (!score.pick_ok || !score.place_ok) {
        tally.failures.push_back(
            {job.seed, label, subtask.text, score.pick_ok, score.place_ok, score.reason, {}});
        if (options.diagnose && result.ok()) {
          auto parsed = classical.ParseScene(*obs, scene.workspace());
          if (parsed.ok()) {
            tally.failures.back().diagnosis =
                Diagnose(episode, poses, truth, *result, score, (*parsed)->heightmap.geometry);
          }
        }
        std::lock_guard<std::mutex> lock(dump_mu);
        Dump(options, classical, job, absl::StrCat(subtask.id, "_", attempt), *obs, scene.workspace());
      }
      const bool right = score.pick_ok && score.place_ok;
      if (right && options.physics) {
        const absl::Status executed = scene.ExecutePickPlace(result->pick.position_m, result->pick.yaw_rad,
                                                             result->place.position_m, result->place.yaw_rad);
        if (executed.ok()) {
          ++tally.executed;
          bool in_goal = false;
          auto evaluation = tasks::EvaluateEpisode(episode, scene.Poses());
          if (evaluation.ok()) {
            for (const tasks::ObjectGoalResult& d : evaluation->details) {
              if (d.object_id == truth.object_id && d.satisfied) in_goal = true;
            }
          }
          tally.executed_in_goal += in_goal;
          if (in_goal) break;
          if (attempt < kMaxRetries) continue;
          (void)scene.MoveObject(truth.object_id, truth.pose, truth.z_m);
          break;
        }
        ++tally.execution_fallbacks;
      }
      // A wrong answer is not executed: the object goes to its true target so later subtasks are scored on
      // the scene they expect.
      (void)scene.MoveObject(truth.object_id, right ? score.moved_pose : truth.pose, truth.z_m);
      break;
    }
  }
}

bool ParseFlags(int argc, char** argv, Options& options) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      std::cerr << "flag " << flag << " needs a value\n";
      return false;
    }
    const std::string value = argv[++i];
    if (flag == "--seeds") {
      options.seeds = std::atoi(value.c_str());
    } else if (flag == "--first_seed") {
      options.first_seed = std::atoi(value.c_str());
    } else if (flag == "--threads") {
      options.threads = std::max(1, std::atoi(value.c_str()));
    } else if (flag == "--out_dir") {
      options.out_dir = value;
    } else if (flag == "--execute") {
      if (value != "physics" && value != "teleport") {
        std::cerr << "--execute must be physics or teleport\n";
        return false;
      }
      options.physics = value == "physics";
    } else if (flag == "--diagnose") {
      if (value != "0" && value != "1" && value != "true" && value != "false" && value != "all") {
        std::cerr << "--diagnose must be 0, 1 or all\n";
        return false;
      }
      options.diagnose = value == "1" || value == "true" || value == "all";
      options.diagnose_all = value == "all";
    } else if (flag == "--verbose") {
      options.verbose = value == "1" || value == "true";
    } else if (flag == "--dump_dir") {
      options.dump_dir = value;
    } else if (flag == "--color_noise") {
      options.scene.color_noise_stddev = std::atof(value.c_str());
    } else if (flag == "--depth_noise_m") {
      options.scene.depth_noise_stddev_m = std::atof(value.c_str());
    } else if (flag == "--backend") {
      if (value != "classical" && value != "learned") {
        std::cerr << "--backend must be classical or learned\n";
        return false;
      }
      options.backend = value;
    } else if (flag == "--model") {
      options.model_path = value;
    } else if (flag == "--out_name") {
      options.out_name = value;
    } else if (flag == "--mask_mode") {
      auto mode = ParseMaskMode(value);
      if (!mode.ok()) {
        std::cerr << mode.status() << "\n";
        return false;
      }
      options.mask_mode = *mode;
    } else if (flag == "--families") {
      options.families = absl::StrSplit(value, ',', absl::SkipEmpty());
    } else if (flag == "--splits") {
      options.splits.clear();
      for (absl::string_view s : absl::StrSplit(value, ',', absl::SkipEmpty())) {
        auto split = tasks::ParseSplit(s);
        if (!split.ok()) {
          std::cerr << split.status() << "\n";
          return false;
        }
        options.splits.push_back(*split);
      }
    } else {
      std::cerr << "unknown flag " << flag << "\n";
      return false;
    }
  }
  if (options.seeds <= 0 || options.seeds > 1000) {
    std::cerr << "--seeds must be in 1..1000\n";
    return false;
  }
  return true;
}

int Run(int argc, char** argv) {
  Options options;
  if (!ParseFlags(argc, argv, options)) return 1;
  auto grounder_or = ClassicalGrounder::Create();
  if (!grounder_or.ok()) {
    std::cerr << grounder_or.status() << "\n";
    return 1;
  }
  const ClassicalGrounder& classical = **grounder_or;
  std::unique_ptr<learned::LearnedGrounder> learned_grounder;
  if (options.backend == "learned") {
    learned::LearnedConfig learned_config;
    learned_config.model_path = options.model_path;
    auto created = learned::LearnedGrounder::Create(learned_config);
    if (!created.ok()) {
      std::cerr << created.status() << "\n";
      return 1;
    }
    learned_grounder = std::move(*created);
  }
  const Grounder& grounder = learned_grounder ? static_cast<const Grounder&>(*learned_grounder) : classical;

  std::vector<Job> jobs;
  for (tasks::Split split : options.splits) {
    for (const std::string& family : options.families) {
      for (int s = 0; s < options.seeds; ++s) jobs.push_back({family, split, options.first_seed + s});
    }
  }
  std::vector<Tally> tallies(jobs.size());
  std::atomic<size_t> next{0};
  std::mutex dump_mu;
  std::vector<std::string> thread_errors(options.threads);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int t = 0; t < options.threads; ++t) {
    threads.emplace_back([&, t] {
      auto scene = testing::SimScene::Create(options.scene);
      if (!scene.ok()) {
        thread_errors[t] = scene.status().ToString();
        return;
      }
      for (size_t j = next++; j < jobs.size(); j = next++) {
        RunEpisode(options, grounder, classical, **scene, jobs[j], tallies[j], dump_mu);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const std::string& e : thread_errors) {
    if (!e.empty()) {
      std::cerr << "sim scene: " << e << "\n";
      return 1;
    }
  }

  // Merge per (split, family), in job order.
  std::map<std::pair<int, std::string>, Tally> merged;
  for (size_t j = 0; j < jobs.size(); ++j) {
    Tally& m = merged[{static_cast<int>(jobs[j].split), jobs[j].family}];
    const Tally& t = tallies[j];
    m.scenes += t.scenes;
    m.subtasks += t.subtasks;
    m.pick_ok += t.pick_ok;
    m.place_ok += t.place_ok;
    m.grounding_errors += t.grounding_errors;
    m.describe_errors += t.describe_errors;
    m.executed += t.executed;
    m.executed_in_goal += t.executed_in_goal;
    m.execution_fallbacks += t.execution_fallbacks;
    m.retries += t.retries;
    m.retry_pick_ok += t.retry_pick_ok;
    m.retry_place_ok += t.retry_place_ok;
    m.failures.insert(m.failures.end(), t.failures.begin(), t.failures.end());
    m.diagnosed.insert(m.diagnosed.end(), t.diagnosed.begin(), t.diagnosed.end());
    m.ground_ms.insert(m.ground_ms.end(), t.ground_ms.begin(), t.ground_ms.end());
  }
  auto percentile = [](std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
  };

  nlohmann::json report;
  report["backend"] = options.backend;
  report["mask_mode"] = std::string(MaskModeName(options.mask_mode));
  if (!options.model_path.empty()) report["model"] = options.model_path;
  report["threads"] = options.threads;
  report["renderer"] = "MuJoCo 2.2.2 + OSMesa, cell camera of deploy/cells/sim_default.yaml (arm gateway sim)";
  report["seeds_per_family"] = options.seeds;
  report["first_seed"] = options.first_seed;
  report["color_noise_stddev"] = options.scene.color_noise_stddev;
  report["depth_noise_stddev_m"] = options.scene.depth_noise_stddev_m;
  report["targets"] = {{"pick", kPickTarget}, {"place", kPlaceTarget}};
  report["wall_time_s"] = seconds;
  report["execution"] = options.physics ? "physics" : "teleport";
  bool all_met = true;
  nlohmann::json accuracy = nlohmann::json::object();
  std::printf("%-6s %-22s %6s %8s %8s %8s %7s %10s %14s  %s\n", "split", "family", "scenes", "subtasks", "pick",
              "place", "errors", "exec_goal", "retries_ok", "target");
  for (tasks::Split split : options.splits) {
    nlohmann::json families = nlohmann::json::object();
    for (const std::string& family : options.families) {
      const Tally& t = merged[{static_cast<int>(split), family}];
      const double pick = t.subtasks ? static_cast<double>(t.pick_ok) / t.subtasks : 0.0;
      const double place = t.subtasks ? static_cast<double>(t.place_ok) / t.subtasks : 0.0;
      const bool met = t.subtasks > 0 && pick >= kPickTarget && place >= kPlaceTarget;
      all_met = all_met && met;
      nlohmann::json f;
      f["scenes"] = t.scenes;
      f["subtasks"] = t.subtasks;
      f["pick_ok"] = t.pick_ok;
      f["place_ok"] = t.place_ok;
      f["pick_rate"] = pick;
      f["place_rate"] = place;
      f["grounding_errors"] = t.grounding_errors;
      f["describe_errors"] = t.describe_errors;
      f["targets_met"] = met;
      f["executed"] = t.executed;
      f["executed_in_goal"] = t.executed_in_goal;
      f["execution_fallbacks"] = t.execution_fallbacks;
      f["retries"] = t.retries;
      f["retry_pick_ok"] = t.retry_pick_ok;
      f["retry_place_ok"] = t.retry_place_ok;
      f["ground_subtask_ms"] = {{"p50", percentile(t.ground_ms, 0.5)}, {"p90", percentile(t.ground_ms, 0.9)},
                                {"calls", t.ground_ms.size()}};
      nlohmann::json failures = nlohmann::json::array();
      for (const Failure& x : t.failures) {
        failures.push_back({{"seed", x.seed}, {"subtask", x.subtask_id}, {"text", x.text}, {"pick_ok", x.pick_ok},
                            {"place_ok", x.place_ok}, {"reason", x.reason}});
        if (!x.diagnosis.is_null()) failures.back()["diagnosis"] = x.diagnosis;
      }
      f["failures"] = failures;
      if (options.diagnose_all) f["diagnosed"] = t.diagnosed;
      families[family] = f;
      std::printf("%-6s %-22s %6d %8d %7.1f%% %7.1f%% %7d %5d/%-4d %8d/%-5d  %s\n",
                  std::string(tasks::SplitName(split)).c_str(), family.c_str(), t.scenes, t.subtasks, 100 * pick,
                  100 * place, t.grounding_errors, t.executed_in_goal, t.executed,
                  std::min(t.retry_pick_ok, t.retry_place_ok), t.retries, met ? "met" : "MISSED");
    }
    accuracy[std::string(tasks::SplitName(split))] = families;
  }
  report["accuracy"] = accuracy;
  report["all_targets_met"] = all_met;
  std::printf("%zu scenes in %.1f s (%d threads)\n", jobs.size(), seconds, options.threads);
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    const std::string path = options.out_dir + "/" + options.out_name;
    std::ofstream(path) << report.dump(2) << "\n";
    std::printf("wrote %s\n", path.c_str());
  }
  return all_met ? 0 : 2;
}

}  // namespace
}  // namespace exs2d::grounding

int main(int argc, char** argv) { return exs2d::grounding::Run(argc, argv); }
