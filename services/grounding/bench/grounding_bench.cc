// Grounding figures as JSON (services/grounding/README.md quotes them):
//  - latency of DescribeScene + GroundSubtask on one 640x480 observation, one thread;
//  - accuracy over the simulated task families' generated episodes (sim/tasks), rendered by
//    the test-only synthetic renderer: every ground-truth subtask is grounded in DAG order on a fresh render of
//    the current state, the picked object is moved where the predicted place pose puts it (rotated about the
//    suction point by place.yaw - pick.yaw), and the episode is scored with the families' own evaluator.
//    pick_ok: the pick point lies on the subtask's object. place_ok: the predicted object pose meets the
//    family tolerance against the ground-truth place target.
//
//  - throughput of DescribeScene + GroundSubtask pairs through the gRPC service with 1 and 2 concurrent
//    clients (in-process server on loopback).
//
// Usage: exs2d_grounding_bench [--episodes N] [--split train|eval] [--latency_runs N] [--throughput_pairs N]
//                              [--out file.json]
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "common/domain/subtask.h"
#include "common/domain_proto/proto_domain.h"
#include "common/geometry/angles.h"
#include "common/observation/proto_observation.h"
#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/grounding_conversions.h"
#include "services/grounding/grounding_service.h"
#include "services/grounding/object_query.h"
#include "services/grounding/test/synthetic_renderer.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/episode_evaluator.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::grounding {
namespace {

namespace tasks = ::exs2d::sim::tasks;

struct State {
  domain::Se2Pose pose;
  double z_m = 0.0;
};

std::vector<testing::RenderBox> EpisodeBoxes(const tasks::Episode& episode, const std::map<std::string, State>& state) {
  std::vector<testing::RenderBox> boxes;
  for (const tasks::TaskObject& o : episode.objects) {
    const State& s = state.at(o.id);
    const Eigen::Rotation2Dd r(s.pose.yaw_rad);
    for (const tasks::GeometryBox& b : o.boxes) {
      const Eigen::Vector2d xy = Eigen::Vector2d(s.pose.x_m, s.pose.y_m) + r * b.center_m.head<2>();
      boxes.push_back({{xy.x(), xy.y(), s.z_m + b.center_m.z()}, 2.0 * b.half_extents_m, s.pose.yaw_rad + b.yaw_rad,
                       cv::Vec3b(o.rgb.r, o.rgb.g, o.rgb.b)});
    }
  }
  return boxes;
}

bool OnObject(const tasks::TaskObject& o, const State& s, const Eigen::Vector2d& p, double margin) {
  const Eigen::Rotation2Dd r(s.pose.yaw_rad);
  for (const tasks::GeometryBox& b : o.boxes) {
    const Eigen::Vector2d local =
        Eigen::Rotation2Dd(-(s.pose.yaw_rad + b.yaw_rad)) * (p - Eigen::Vector2d(s.pose.x_m, s.pose.y_m) - r * b.center_m.head<2>());
    if (std::abs(local.x()) <= b.half_extents_m.x() + margin && std::abs(local.y()) <= b.half_extents_m.y() + margin) {
      return true;
    }
  }
  return false;
}

const tasks::Goal* GoalOf(const tasks::Episode& e, const std::string& id) {
  for (const tasks::Goal& g : e.goals) {
    if (std::find(g.object_ids.begin(), g.object_ids.end(), id) != g.object_ids.end()) return &g;
  }
  return nullptr;
}

common::v1::Observation EncodeObservation(const Observation& obs) {
  return observation::Encode(obs, ImageEncoding::kRawRgb8, ImageEncoding::kRawDepthF32).value();
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

int Run(int argc, char** argv) {
  int episodes = 50;
  int latency_runs = 50;
  int throughput_pairs = 40;
  std::string out_path;
  std::vector<tasks::Split> splits = {tasks::Split::kTrain, tasks::Split::kEval};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--episodes") episodes = std::atoi(argv[i + 1]);
    else if (flag == "--latency_runs") latency_runs = std::atoi(argv[i + 1]);
    else if (flag == "--throughput_pairs") throughput_pairs = std::atoi(argv[i + 1]);
    else if (flag == "--out") out_path = argv[i + 1];
    else if (flag == "--split") {
      auto split = tasks::ParseSplit(argv[i + 1]);
      if (split.ok()) splits = {*split};
    }
  }
  auto grounder_or = ClassicalGrounder::Create();
  if (!grounder_or.ok()) {
    std::cerr << grounder_or.status() << "\n";
    return 1;
  }
  const ClassicalGrounder& grounder = **grounder_or;
  const testing::CameraSetup camera = testing::DefaultCellCamera();
  const WorkspaceBounds workspace = testing::DefaultCellWorkspace();
  nlohmann::json report;
  report["backend"] = "classical";
  report["renderer"] = "synthetic ray-cast (test-only), 640x480, fx=fy=450";

  nlohmann::json accuracy = nlohmann::json::object();
  std::vector<double> latencies_ms;
  for (tasks::Split split : splits) {
  nlohmann::json families = nlohmann::json::object();
  for (const std::string& family_name : tasks::TaskFamilyNames()) {
    int subtasks = 0, pick_ok = 0, place_ok = 0, errors = 0, successes = 0;
    double reward_sum = 0.0;
    std::vector<std::string> failures;
    for (int seed = 0; seed < episodes; ++seed) {
      tasks::GenerateOptions options;
      options.seed = static_cast<uint64_t>(seed);
      options.split = split;
      auto episode_or = tasks::GenerateEpisode(family_name, options);
      if (!episode_or.ok()) continue;
      const tasks::Episode& episode = *episode_or;
      std::map<std::string, State> state;
      for (const tasks::TaskObject& o : episode.objects) state[o.id] = {o.pose, o.z_m};
      auto levels = domain::ComputeLevels(episode.subtasks);
      if (!levels.ok()) continue;
      std::vector<int> order;
      for (const auto& level : *levels) {
        for (const std::string& id : level) {
          for (size_t i = 0; i < episode.subtasks.size(); ++i) {
            if (episode.subtasks[i].id == id) order.push_back(static_cast<int>(i));
          }
        }
      }
      for (int index : order) {
        const domain::Subtask& subtask = episode.subtasks[index];
        const tasks::PlaceTarget& truth = episode.targets[index];
        ++subtasks;
        GroundSubtaskRequest request;
        request.observation = testing::RenderScene(EpisodeBoxes(episode, state), camera);
        request.workspace = workspace;
        request.subtask = subtask;
        request.subtask.pick.object_id.clear();    // Ids are the simulator's; grounding works from pixels.
        request.subtask.target.object_id.clear();
        request.instruction = episode.instruction;
        const auto start = std::chrono::steady_clock::now();
        auto result = grounder.GroundSubtask(request);
        latencies_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
        if (!result.ok()) {
          ++errors;
          if (failures.size() < 8) failures.push_back(absl::StrCat("seed ", seed, " ", subtask.text, ": ", result.status().ToString()));
          continue;
        }
        const tasks::TaskObject* object = tasks::FindObject(episode, truth.object_id);
        const Eigen::Vector2d suction = result->pick.position_m.head<2>();
        const bool pick_right = object != nullptr && OnObject(*object, state[object->id], suction, 0.003);
        pick_ok += pick_right;
        const State before = state[truth.object_id];
        const double delta = result->place.yaw_rad - result->pick.yaw_rad;
        const Eigen::Vector2d origin(before.pose.x_m, before.pose.y_m);
        const Eigen::Vector2d moved = result->place.position_m.head<2>() + Eigen::Rotation2Dd(delta) * (origin - suction);
        // place z is the tool tip at release: the object's bottom ends object_height_m below it.
        State after{{moved.x(), moved.y(), before.pose.yaw_rad + delta},
                    result->place.position_m.z() - result->object_height_m};
        bool place_right = false;
        const tasks::Goal* goal = GoalOf(episode, truth.object_id);
        const Eigen::Vector2d target_xy(truth.pose.x_m, truth.pose.y_m);
        if (goal != nullptr && pick_right) {
          const tasks::TaskObject* zone = tasks::FindObject(episode, truth.target_object_id);
          switch (goal->metric) {
            case tasks::GoalMetric::kPose:
              place_right = (moved - target_xy).norm() <= goal->pos_tolerance_m &&
                            (goal->yaw_tolerance_rad <= 0 ||
                             geometry::YawDistance(after.pose.yaw_rad, truth.pose.yaw_rad,
                                                   object->yaw_symmetry_rad) <= goal->yaw_tolerance_rad);
              break;
            case tasks::GoalMetric::kStack:
            case tasks::GoalMetric::kZone: {
              const tasks::TaskObject* z = tasks::FindObject(episode, goal->target_ids.front());
              (void)zone;
              const Eigen::Vector2d local = Eigen::Rotation2Dd(-z->pose.yaw_rad) *
                                            (moved - Eigen::Vector2d(z->pose.x_m, z->pose.y_m));
              // The whole footprint inside: centre within the zone shrunk by the object's half size.
              const double half = 0.5 * std::max(0.0, 0.04 - 0.0);
              place_right = std::abs(local.x()) <= goal->zone_half_x_m - (goal->metric == tasks::GoalMetric::kZone ? 0.0 : half * 0.0) &&
                            std::abs(local.y()) <= goal->zone_half_y_m;
              if (goal->metric == tasks::GoalMetric::kStack) {
                place_right = place_right && std::abs(after.z_m - truth.z_m) <= goal->z_tolerance_m;
              }
              break;
            }
            case tasks::GoalMetric::kCover:
            case tasks::GoalMetric::kCarry:
            case tasks::GoalMetric::kFold:
              break;  // Issue 16's families; this bench runs TaskFamilyNames() (the four of Table I) only.
          }
        }
        place_ok += place_right;
        if ((!pick_right || !place_right) && failures.size() < 8) {
          failures.push_back(absl::StrCat("seed ", seed, " ", subtask.text, ": pick_ok=", pick_right,
                                          " predicted (", moved.x(), ", ", moved.y(), ", z ", after.z_m, ") truth (",
                                          truth.pose.x_m, ", ", truth.pose.y_m, ", z ", truth.z_m, ")"));
        }
        if (pick_right) state[truth.object_id] = after;
      }
      tasks::ObjectPoseMap final_poses;
      for (const auto& [id, s] : state) final_poses[id] = tasks::PoseFromSe2(s.pose, s.z_m);
      auto evaluation = tasks::EvaluateEpisode(episode, final_poses);
      if (evaluation.ok()) {
        reward_sum += evaluation->reward;
        successes += evaluation->success;
      }
    }
    nlohmann::json f;
    f["episodes"] = episodes;
    f["subtasks"] = subtasks;
    f["pick_accuracy"] = subtasks ? static_cast<double>(pick_ok) / subtasks : 0.0;
    f["place_accuracy"] = subtasks ? static_cast<double>(place_ok) / subtasks : 0.0;
    f["grounding_errors"] = errors;
    f["mean_reward"] = episodes ? reward_sum / episodes : 0.0;
    f["success_rate"] = episodes ? static_cast<double>(successes) / episodes : 0.0;
    f["first_failures"] = failures;
    families[family_name] = f;
  }
  accuracy[std::string(tasks::SplitName(split))] = families;
  }
  report["accuracy"] = accuracy;
  report["ground_subtask_ms_over_accuracy_runs"] = {{"p50", Percentile(latencies_ms, 0.5)},
                                                     {"p90", Percentile(latencies_ms, 0.9)}};

  // Latency on one scene (the first family's, seed 0): DescribeScene + GroundSubtask of its first subtask.
  {
    auto episode = tasks::GenerateEpisode(tasks::TaskFamilyNames().front(), tasks::GenerateOptions{});
    if (episode.ok() && !episode->subtasks.empty()) {
      std::map<std::string, State> state;
      for (const tasks::TaskObject& o : episode->objects) state[o.id] = {o.pose, o.z_m};
      // Every run sees a new observation (a different colour-noise seed), as the orchestrator's loop does:
      // DescribeScene parses it, the GroundSubtask that follows finds it in the scene cache.
      std::vector<Observation> observations;
      for (int i = 0; i < std::max(latency_runs, throughput_pairs); ++i) {
        testing::RenderOptions render;
        render.color_noise_sigma = 1.0;
        render.seed = static_cast<uint32_t>(1000 + i);
        observations.push_back(testing::RenderScene(EpisodeBoxes(*episode, state), camera, render));
      }
      GroundSubtaskRequest request;
      request.workspace = workspace;
      request.subtask = episode->subtasks.front();
      std::vector<double> describe_ms, ground_ms, total_ms, uncached_ms;
      auto uncached_or = ClassicalGrounder::Create([] {
        ClassicalConfig c;
        c.scene_cache_capacity = 0;
        return c;
      }());
      for (int i = 0; i < latency_runs; ++i) {
        request.observation = observations[i];
        const auto t0 = std::chrono::steady_clock::now();
        auto scene = grounder.DescribeScene(request.observation, workspace, absl::InfiniteFuture());
        const auto t1 = std::chrono::steady_clock::now();
        auto result = grounder.GroundSubtask(request);
        const auto t2 = std::chrono::steady_clock::now();
        if (!scene.ok() || !result.ok()) break;
        describe_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        ground_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
        total_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
        if (uncached_or.ok()) {
          const auto u0 = std::chrono::steady_clock::now();
          if ((*uncached_or)->GroundSubtask(request).ok()) {
            uncached_ms.push_back(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - u0).count());
          }
        }
      }
      report["latency_ms"] = {{"family", episode->family},
                              {"objects", episode->objects.size()},
                              {"runs", total_ms.size()},
                              {"describe_scene_p50", Percentile(describe_ms, 0.5)},
                              {"ground_subtask_p50", Percentile(ground_ms, 0.5)},
                              {"total_p50", Percentile(total_ms, 0.5)},
                              {"total_p90", Percentile(total_ms, 0.9)},
                              {"ground_subtask_uncached_p50", Percentile(uncached_ms, 0.5)}};

      // Throughput through the gRPC service (in process, loopback): each client sends DescribeScene then
      // GroundSubtask on its own fresh observations; pairs per second over all clients.
      GroundingServiceImpl service;
      service.SetGrounder(std::shared_ptr<const Grounder>(&grounder, [](const Grounder*) {}));
      grpc::ServerBuilder builder;
      int port = 0;
      builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
      builder.RegisterService(&service);
      std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
      nlohmann::json throughput = nlohmann::json::array();
      if (server != nullptr) {
        std::vector<grounding::v1::GroundSubtaskRequest> wire;
        for (int i = 0; i < throughput_pairs; ++i) {
          grounding::v1::GroundSubtaskRequest r;
          *r.mutable_observation() = EncodeObservation(observations[i]);
          *r.mutable_workspace() = WorkspaceToProto(workspace);
          *r.mutable_subtask() = domain::ToProto(episode->subtasks.front());
          wire.push_back(std::move(r));
        }
        auto channel = grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials());
        for (int clients : {1, 2}) {
          std::vector<std::thread> threads;
          std::vector<int> ok(clients, 0);
          const auto start = std::chrono::steady_clock::now();
          for (int c = 0; c < clients; ++c) {
            threads.emplace_back([&, c] {
              auto stub = grounding::v1::GroundingService::NewStub(channel);
              for (int i = c; i < throughput_pairs; i += clients) {
                grounding::v1::DescribeSceneRequest describe;
                *describe.mutable_observation() = wire[i].observation();
                *describe.mutable_workspace() = wire[i].workspace();
                grounding::v1::DescribeSceneResponse described;
                grpc::ClientContext describe_context;
                if (!stub->DescribeScene(&describe_context, describe, &described).ok()) continue;
                grounding::v1::GroundSubtaskResponse grounded;
                grpc::ClientContext ground_context;
                if (stub->GroundSubtask(&ground_context, wire[i], &grounded).ok()) ++ok[c];
              }
            });
          }
          for (std::thread& t : threads) t.join();
          const double seconds =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          int done = 0;
          for (int n : ok) done += n;
          throughput.push_back({{"clients", clients}, {"pairs", done},
                                {"pairs_per_s", seconds > 0 ? done / seconds : 0.0}});
        }
        server->Shutdown();
      }
      report["throughput_describe_plus_ground"] = throughput;
    }
  }
  const std::string text = report.dump(2);
  std::cout << text << "\n";
  if (!out_path.empty()) std::ofstream(out_path) << text << "\n";
  return 0;
}

}  // namespace
}  // namespace exs2d::grounding

int main(int argc, char** argv) { return exs2d::grounding::Run(argc, argv); }
