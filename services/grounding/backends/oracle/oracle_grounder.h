// The oracle grounding backend: perfect upstream predictions for the simulated cell (the paper's Table II
// row "with oracle"). It does not look at the images: every call asks the arm gateway that rendered the
// observation (Observation::world_id names the simulated world) for that world's ground truth
// (exs2d.arm.v1 GetWorldTruth):
//   - DescribeScene: the episode's objects where the physics state has them now, with the episode's own ids
//     (so a subtask generated from it names the ground-truth objects), masks drawn from their footprints;
//     a bowl of the sim's one bowl geometry (sim/tasks/object_factory.h) carries that geometry's opening
//     (walls, floor, octagon chamfer: SceneObject.opening), so the planners see its hollow, not a solid box;
//   - GroundSubtask: the scripted demonstrator's closed-loop pick and place for the ground-truth subtask the
//     request's subtask stands for (matched by object ids, else by category, colour and label; sim/tasks/
//     oracle.h OracleActionFor), the picked object's height and footprint from the scene. Mask mode and
//     refinement change nothing: the answer is exact;
//   - Detect / Segment: the ground-truth objects a query names / the object under a box.
// On a hardware cell (an observation without world_id) every call is FAILED_PRECONDITION: there is no
// ground truth to read.
//
// Frames and units: as grounder.h (world frame, meters, radians; masks on HeightmapGeometry::Create(
// workspace, pixel_size_m())). Thread-safety: const methods, safe concurrently (one shared gRPC channel).
// Status codes: grounder.h's, plus FAILED_PRECONDITION (no world_id; the gateway is not a simulation or its
// world was never reset), NOT_FOUND (no ground-truth subtask picks the object; unknown world), UNAVAILABLE
// (the gateway is unreachable, or refuses the channel's TLS), UNAUTHENTICATED (the gateway wants a token).
// Create: INVALID_ARGUMENT "oracle.arm_gateway_target: required", or "oracle: channel option ..." for TLS or
// token files that cannot be used.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_ORACLE_ORACLE_GROUNDER_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_ORACLE_ORACLE_GROUNDER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "exs2d/arm/v1/arm_gateway.grpc.pb.h"
#include "services/grounding/backends/oracle/oracle_config.h"
#include "services/grounding/grounder.h"

namespace exs2d::grounding {

class OracleGrounder final : public Grounder {
 public:
  static absl::StatusOr<std::unique_ptr<OracleGrounder>> Create(const OracleConfig& config);

  double pixel_size_m() const override { return config_.pixel_size_m; }
  absl::string_view backend_name() const override { return "oracle"; }

  absl::StatusOr<SceneResult> DescribeScene(const Observation& observation, const WorkspaceBounds& workspace,
                                            absl::Time deadline) const override;
  absl::StatusOr<std::vector<Detection>> Detect(const Observation& observation, const WorkspaceBounds& workspace,
                                                const std::vector<std::string>& queries,
                                                absl::Time deadline) const override;
  absl::StatusOr<SegmentResult> Segment(const Observation& observation, const WorkspaceBounds& workspace,
                                        const cv::Rect& box_px, absl::Time deadline) const override;
  absl::StatusOr<GroundingResult> GroundSubtask(const GroundSubtaskRequest& request) const override;

 private:
  OracleGrounder(OracleConfig config, std::unique_ptr<arm::v1::ArmGatewayService::Stub> stub)
      : config_(std::move(config)), stub_(std::move(stub)) {}

  // GetWorldTruth for the observation's world; `subtask` may be null.
  absl::StatusOr<arm::v1::GetWorldTruthResponse> Truth(const Observation& observation,
                                                       const domain::Subtask* subtask, absl::Time deadline) const;
  absl::StatusOr<SceneResult> SceneOf(const Observation& observation, const WorkspaceBounds& workspace,
                                      const domain::Subtask* subtask, absl::Time deadline,
                                      arm::v1::GetWorldTruthResponse* truth) const;

  OracleConfig config_;
  std::unique_ptr<arm::v1::ArmGatewayService::Stub> stub_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_ORACLE_ORACLE_GROUNDER_H_
