// TaskRecorder that writes one MCAP file per task (mcap_writer.h), `<dir>/<task id>.mcap`, with protobuf
// schemas (each schema a google.protobuf.FileDescriptorSet of the message's file and its imports, what
// Foxglove Studio and the MCAP readers decode with):
//
//   /events            exs2d.orchestrator.v1.TaskEvent     every event, as streamed to clients
//   /subtasks          exs2d.common.v1.SubtaskDag          each generated plan (DAG with precedence)
//   /observation       exs2d.common.v1.Observation         intrinsics, camera pose, image sizes; the
//                                                          pixels are on /camera/* (stored once)
//   /camera/color      foxglove.CompressedImage            the colour image, for Foxglove's image panel: a
//                                                          JPEG or PNG as captured; RAW_RGB8 as lossless PNG
//                                                          (RawImage rgb8 only if it cannot be encoded)
//   /camera/depth      foxglove.RawImage or CompressedImage the depth image (32FC1, 16UC1, or 16-bit PNG)
//   /scene             exs2d.common.v1.SceneDescription    each scene description e_t
//   /grounded_action   exs2d.grounding.v1.GroundSubtaskResponse
//   /round/planned     exs2d.coordination.v1.PlanRoundResponse   assignments + the planned trajectory
//   /round/executed    exs2d.arm.v1.ExecuteRoundResponse   progress (arm states on the shared clock), result
//
// The file is opened at TaskAccepted and finished at TaskFinished; a task whose file cannot be written is
// logged once and not recorded further (recording never fails a task).
//
// Thread-safety: thread-safe (one mutex; file writes happen under it).
#ifndef EXS2D_SERVICES_ORCHESTRATOR_RECORDING_MCAP_TASK_RECORDER_H_
#define EXS2D_SERVICES_ORCHESTRATOR_RECORDING_MCAP_TASK_RECORDER_H_

#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "absl/status/statusor.h"
#include "services/orchestrator/recording/mcap_writer.h"
#include "services/orchestrator/recording/task_recorder.h"

namespace exs2d::orchestrator::recording {

class McapTaskRecorder final : public TaskRecorder {
 public:
  // Creates `dir` when missing. INVALID_ARGUMENT naming recording.dir when it is empty or cannot be made.
  static absl::StatusOr<std::shared_ptr<McapTaskRecorder>> Create(const std::string& dir);

  void OnEvent(const v1::TaskEvent& event) override;
  void OnMessage(const std::string& task_id, absl::string_view topic,
                 const google::protobuf::Message& message) override;
  absl::StatusOr<std::string> RecordingPath(const std::string& task_id) const override;

  // `<dir>/<task id>.mcap` (characters other than [A-Za-z0-9._-] in the id become '_').
  std::string PathFor(const std::string& task_id) const;

 private:
  struct Open {
    std::unique_ptr<McapWriter> writer;
    std::map<std::string, uint16_t> schemas;   // full message name -> id
    std::map<std::string, uint16_t> channels;  // topic -> id
  };

  explicit McapTaskRecorder(std::string dir) : dir_(std::move(dir)) {}

  // Writes under mutex_; drops the task's recording on a write error.
  void WriteLocked(const std::string& task_id, Open& open, const std::string& topic, const std::string& schema_name,
                   const std::string& schema_data, const std::string& bytes, uint64_t time_ns);
  void WriteMessageLocked(const std::string& task_id, Open& open, const std::string& topic,
                          const google::protobuf::Message& message, uint64_t time_ns);
  void WriteImagesLocked(const std::string& task_id, Open& open, const google::protobuf::Message& observation,
                         uint64_t time_ns);

  const std::string dir_;
  mutable std::mutex mutex_;
  std::map<std::string, Open> open_;   // guarded by mutex_
  std::set<std::string> finished_;     // guarded by mutex_
};

// google.protobuf.FileDescriptorSet (serialized) of `descriptor`'s file and every file it imports, imports
// first: the "protobuf" schema encoding of MCAP.
std::string FileDescriptorSetOf(const google::protobuf::Descriptor* descriptor);

}  // namespace exs2d::orchestrator::recording

#endif  // EXS2D_SERVICES_ORCHESTRATOR_RECORDING_MCAP_TASK_RECORDER_H_
