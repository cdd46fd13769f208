// What the orchestrator records about each task, behind one small interface so the loop only calls hooks:
//
//   recording::Record(task_id, "/observation", captured.observation());   // in the loop, one line per site
//
// Every stored TaskEvent reaches the recorder from EventLog::Append (OnEvent); a TaskAccepted event opens the
// task's recording and TaskFinished closes it. The other hooks hand over what the loop saw between events:
// the full observation (colour + depth), the scene description, each grounded action, each planned round
// (assignments + the synchronized trajectory) and the executed round's progress and result (arm states on
// the shared clock). Topics are fixed names ("/observation", "/scene", "/grounded_action",
// "/round/planned", "/round/executed"); messages are logged at the wall-clock time of the hook (ns since the
// epoch), the clock the events carry too.
//
// The process has at most one recorder (InstallTaskRecorder); without one every hook is a no-op.
//
// Thread-safety: implementations must be thread-safe (hooks come from every task thread); the install
// functions are thread-safe.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_RECORDING_TASK_RECORDER_H_
#define EXS2D_SERVICES_ORCHESTRATOR_RECORDING_TASK_RECORDER_H_

#include <google/protobuf/message.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "exs2d/orchestrator/v1/orchestrator.pb.h"

namespace exs2d::orchestrator::recording {

class TaskRecorder {
 public:
  virtual ~TaskRecorder() = default;

  virtual void OnEvent(const v1::TaskEvent& event) = 0;
  virtual void OnMessage(const std::string& task_id, absl::string_view topic,
                         const google::protobuf::Message& message) = 0;
  // The finished recording of a task: its file path. NOT_FOUND when the task was not recorded (recording off,
  // or another process ran it), UNAVAILABLE while it is still being written.
  virtual absl::StatusOr<std::string> RecordingPath(const std::string& task_id) const = 0;
};

// Installs `recorder` for the process (nullptr removes it).
void InstallTaskRecorder(std::shared_ptr<TaskRecorder> recorder);
// The installed recorder, or nullptr.
std::shared_ptr<TaskRecorder> InstalledTaskRecorder();

// The hooks.
void RecordEvent(const v1::TaskEvent& event);
void Record(const std::string& task_id, absl::string_view topic, const google::protobuf::Message& message);

}  // namespace exs2d::orchestrator::recording

#endif  // EXS2D_SERVICES_ORCHESTRATOR_RECORDING_TASK_RECORDER_H_
