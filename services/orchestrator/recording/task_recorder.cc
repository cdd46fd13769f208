#include "services/orchestrator/recording/task_recorder.h"

#include <mutex>
#include <utility>

namespace exs2d::orchestrator::recording {
namespace {

std::mutex& RecorderMutex() {
  static std::mutex mutex;
  return mutex;
}

std::shared_ptr<TaskRecorder>& RecorderSlot() {
  static auto* slot = new std::shared_ptr<TaskRecorder>();
  return *slot;
}

}  // namespace

void InstallTaskRecorder(std::shared_ptr<TaskRecorder> recorder) {
  std::lock_guard<std::mutex> lock(RecorderMutex());
  RecorderSlot() = std::move(recorder);
}

std::shared_ptr<TaskRecorder> InstalledTaskRecorder() {
  std::lock_guard<std::mutex> lock(RecorderMutex());
  return RecorderSlot();
}

void RecordEvent(const v1::TaskEvent& event) {
  if (std::shared_ptr<TaskRecorder> recorder = InstalledTaskRecorder()) recorder->OnEvent(event);
}

void Record(const std::string& task_id, absl::string_view topic, const google::protobuf::Message& message) {
  if (std::shared_ptr<TaskRecorder> recorder = InstalledTaskRecorder()) recorder->OnMessage(task_id, topic, message);
}

}  // namespace exs2d::orchestrator::recording
