#include "services/orchestrator/recording/mcap_task_recorder.h"

#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/timestamp.pb.h>
#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <functional>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/image/image_codec.h"
#include "exs2d/common/v1/image.pb.h"

namespace exs2d::orchestrator::recording {
namespace {

using google::protobuf::FileDescriptor;
using google::protobuf::FileDescriptorProto;
using google::protobuf::FileDescriptorSet;

uint64_t NowNs() { return static_cast<uint64_t>(absl::ToUnixNanos(absl::Now())); }

uint64_t EventTimeNs(const v1::TaskEvent& event) {
  if (!event.has_time()) return NowNs();
  return static_cast<uint64_t>(google::protobuf::util::TimeUtil::TimestampToNanoseconds(event.time()));
}

void AddFileWithImports(const FileDescriptor* file, std::set<std::string>* seen, FileDescriptorSet* set) {
  if (!seen->insert(file->name()).second) return;
  for (int i = 0; i < file->dependency_count(); ++i) AddFileWithImports(file->dependency(i), seen, set);
  file->CopyTo(set->add_file());
}

// foxglove/CompressedImage.proto and foxglove/RawImage.proto as Foxglove publishes them (field numbers and
// types), built here so the repository carries no third-party .proto files.
std::string FoxgloveImageSchema(bool raw) {
  FileDescriptorSet set;
  std::set<std::string> seen;
  AddFileWithImports(google::protobuf::Timestamp::descriptor()->file(), &seen, &set);
  FileDescriptorProto* file = set.add_file();
  file->set_name(raw ? "foxglove/RawImage.proto" : "foxglove/CompressedImage.proto");
  file->set_package("foxglove");
  file->set_syntax("proto3");
  file->add_dependency("google/protobuf/timestamp.proto");
  auto* message = file->add_message_type();
  message->set_name(raw ? "RawImage" : "CompressedImage");
  auto field = [&](const char* name, int number, google::protobuf::FieldDescriptorProto::Type type) {
    auto* f = message->add_field();
    f->set_name(name);
    f->set_number(number);
    f->set_type(type);
    f->set_label(google::protobuf::FieldDescriptorProto::LABEL_OPTIONAL);
    if (type == google::protobuf::FieldDescriptorProto::TYPE_MESSAGE) f->set_type_name(".google.protobuf.Timestamp");
  };
  using T = google::protobuf::FieldDescriptorProto;
  field("timestamp", 1, T::TYPE_MESSAGE);
  if (raw) {
    field("frame_id", 7, T::TYPE_STRING);
    field("width", 2, T::TYPE_FIXED32);
    field("height", 3, T::TYPE_FIXED32);
    field("encoding", 4, T::TYPE_STRING);
    field("step", 5, T::TYPE_FIXED32);
    field("data", 6, T::TYPE_BYTES);
  } else {
    field("frame_id", 4, T::TYPE_STRING);
    field("data", 2, T::TYPE_BYTES);
    field("format", 3, T::TYPE_STRING);
  }
  return set.SerializeAsString();
}

// Wire-format encoders for the two Foxglove messages (fields in number order).
void PutBytesField(google::protobuf::io::CodedOutputStream* out, int number, const std::string& bytes) {
  out->WriteTag(static_cast<uint32_t>(number << 3 | 2));
  out->WriteVarint32(static_cast<uint32_t>(bytes.size()));
  out->WriteRaw(bytes.data(), static_cast<int>(bytes.size()));
}
void PutFixed32Field(google::protobuf::io::CodedOutputStream* out, int number, uint32_t value) {
  out->WriteTag(static_cast<uint32_t>(number << 3 | 5));
  out->WriteLittleEndian32(value);
}

std::string CompressedImage(const google::protobuf::Timestamp& time, const std::string& data, const std::string& format,
                            const std::string& frame) {
  std::string out;
  {
    google::protobuf::io::StringOutputStream stream(&out);
    google::protobuf::io::CodedOutputStream coded(&stream);
    PutBytesField(&coded, 1, time.SerializeAsString());
    PutBytesField(&coded, 2, data);
    PutBytesField(&coded, 3, format);
    PutBytesField(&coded, 4, frame);
  }
  return out;
}

std::string RawImage(const google::protobuf::Timestamp& time, uint32_t width, uint32_t height,
                     const std::string& encoding, uint32_t step, const std::string& data, const std::string& frame) {
  std::string out;
  {
    google::protobuf::io::StringOutputStream stream(&out);
    google::protobuf::io::CodedOutputStream coded(&stream);
    PutBytesField(&coded, 1, time.SerializeAsString());
    PutFixed32Field(&coded, 2, width);
    PutFixed32Field(&coded, 3, height);
    PutBytesField(&coded, 4, encoding);
    PutFixed32Field(&coded, 5, step);
    PutBytesField(&coded, 6, data);
    PutBytesField(&coded, 7, frame);
  }
  return out;
}

absl::StatusOr<std::string> RawRgbToPng(const common::v1::Image& image) {
  EncodedImage raw;
  raw.width = static_cast<int>(image.width());
  raw.height = static_cast<int>(image.height());
  raw.encoding = ImageEncoding::kRawRgb8;
  raw.data = image.data();
  absl::StatusOr<cv::Mat> rgb = DecodeColorImage(raw);
  if (!rgb.ok()) return rgb.status();
  absl::StatusOr<EncodedImage> png = EncodeColorImage(*rgb, ImageEncoding::kPng);
  if (!png.ok()) return png.status();
  return std::move(png->data);
}

// The observation as recorded on /observation: everything but the pixels, which /camera/color and
// /camera/depth carry (losslessly), so a frame is stored once.
common::v1::Observation WithoutPixels(const common::v1::Observation& observation) {
  common::v1::Observation copy = observation;
  if (copy.has_color()) copy.mutable_color()->clear_data();
  if (copy.has_depth()) copy.mutable_depth()->clear_data();
  return copy;
}

}  // namespace

std::string FileDescriptorSetOf(const google::protobuf::Descriptor* descriptor) {
  FileDescriptorSet set;
  std::set<std::string> seen;
  AddFileWithImports(descriptor->file(), &seen, &set);
  return set.SerializeAsString();
}

absl::StatusOr<std::shared_ptr<McapTaskRecorder>> McapTaskRecorder::Create(const std::string& dir) {
  if (dir.empty()) return absl::InvalidArgumentError("recording.dir: must not be empty when recording is on");
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    return absl::InvalidArgumentError(absl::StrCat("recording.dir: cannot create '", dir, "': ", error.message()));
  }
  return std::shared_ptr<McapTaskRecorder>(new McapTaskRecorder(dir));
}

std::string McapTaskRecorder::PathFor(const std::string& task_id) const {
  std::string name = task_id;
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-';
    if (!ok) c = '_';
  }
  return absl::StrCat(dir_, "/", name, ".mcap");
}

void McapTaskRecorder::WriteLocked(const std::string& task_id, Open& open, const std::string& topic,
                                   const std::string& schema_name, const std::string& schema_data,
                                   const std::string& bytes, uint64_t time_ns) {
  absl::Status status = [&]() -> absl::Status {
    auto channel = open.channels.find(topic);
    if (channel == open.channels.end()) {
      auto schema = open.schemas.find(schema_name);
      if (schema == open.schemas.end()) {
        absl::StatusOr<uint16_t> id = open.writer->AddSchema(schema_name, "protobuf", schema_data);
        if (!id.ok()) return id.status();
        schema = open.schemas.emplace(schema_name, *id).first;
      }
      absl::StatusOr<uint16_t> id = open.writer->AddChannel(schema->second, topic, "protobuf");
      if (!id.ok()) return id.status();
      channel = open.channels.emplace(topic, *id).first;
    }
    return open.writer->WriteMessage(channel->second, time_ns, time_ns, bytes);
  }();
  if (!status.ok()) {
    spdlog::warn("recording of task {} stopped: {}", task_id, status.ToString());
    open_.erase(task_id);
  }
}

void McapTaskRecorder::WriteMessageLocked(const std::string& task_id, Open& open, const std::string& topic,
                                          const google::protobuf::Message& message, uint64_t time_ns) {
  const google::protobuf::Descriptor* descriptor = message.GetDescriptor();
  const std::string& name = descriptor->full_name();
  const std::string schema = open.schemas.count(name) != 0 ? std::string() : FileDescriptorSetOf(descriptor);
  WriteLocked(task_id, open, topic, name, schema, message.SerializeAsString(), time_ns);
}

void McapTaskRecorder::WriteImagesLocked(const std::string& task_id, Open& open,
                                         const google::protobuf::Message& message, uint64_t time_ns) {
  const auto* observation = dynamic_cast<const common::v1::Observation*>(&message);
  if (observation == nullptr) return;
  const google::protobuf::Timestamp time =
      observation->has_capture_time() ? observation->capture_time()
                                      : google::protobuf::util::TimeUtil::NanosecondsToTimestamp(
                                            static_cast<int64_t>(time_ns));
  const auto write_image = [&](const std::string& topic, const common::v1::Image& image) {
    const std::string frame = "camera";
    switch (image.encoding()) {
      case common::v1::IMAGE_ENCODING_JPEG:
      case common::v1::IMAGE_ENCODING_PNG:
        WriteLocked(task_id, open, topic, "foxglove.CompressedImage", FoxgloveImageSchema(false),
                    CompressedImage(time, image.data(),
                                    image.encoding() == common::v1::IMAGE_ENCODING_JPEG ? "jpeg" : "png", frame),
                    time_ns);
        break;
      case common::v1::IMAGE_ENCODING_RAW_RGB8: {
        // Lossless PNG: about a quarter of the raw bytes on the simulated cell's renders, and Foxglove's
        // image panel shows it the same. Raw when the frame cannot be encoded (it is then malformed anyway).
        absl::StatusOr<std::string> png = RawRgbToPng(image);
        if (png.ok()) {
          WriteLocked(task_id, open, topic, "foxglove.CompressedImage", FoxgloveImageSchema(false),
                      CompressedImage(time, *png, "png", frame), time_ns);
        } else {
          WriteLocked(
              task_id, open, topic, "foxglove.RawImage", FoxgloveImageSchema(true),
              RawImage(time, image.width(), image.height(), "rgb8", image.width() * 3, image.data(), frame),
              time_ns);
        }
        break;
      }
      case common::v1::IMAGE_ENCODING_RAW_DEPTH_F32:
        WriteLocked(task_id, open, topic, "foxglove.RawImage", FoxgloveImageSchema(true),
                    RawImage(time, image.width(), image.height(), "32FC1", image.width() * 4, image.data(), frame),
                    time_ns);
        break;
      case common::v1::IMAGE_ENCODING_RAW_DEPTH_U16_MM:
        WriteLocked(task_id, open, topic, "foxglove.RawImage", FoxgloveImageSchema(true),
                    RawImage(time, image.width(), image.height(), "16UC1", image.width() * 2, image.data(), frame),
                    time_ns);
        break;
      default:
        break;
    }
  };
  if (observation->has_color()) write_image("/camera/color", observation->color());
  if (open_.count(task_id) == 0) return;  // a write error dropped the recording
  if (observation->has_depth()) write_image("/camera/depth", observation->depth());
}

void McapTaskRecorder::OnEvent(const v1::TaskEvent& event) {
  const std::string& task_id = event.task_id();
  std::lock_guard<std::mutex> lock(mutex_);
  if (event.has_accepted() && open_.count(task_id) == 0 && finished_.count(task_id) == 0) {
    absl::StatusOr<std::unique_ptr<McapWriter>> writer = McapWriter::Open(PathFor(task_id), "exs2d orchestrator");
    if (!writer.ok()) {
      spdlog::warn("task {} is not recorded: {}", task_id, writer.status().ToString());
      return;
    }
    open_[task_id].writer = *std::move(writer);
  }
  auto it = open_.find(task_id);
  if (it == open_.end()) return;
  const uint64_t time_ns = EventTimeNs(event);
  WriteMessageLocked(task_id, it->second, "/events", event, time_ns);
  it = open_.find(task_id);
  if (it == open_.end()) return;
  if (event.has_subtasks_generated()) {
    WriteMessageLocked(task_id, it->second, "/subtasks", event.subtasks_generated().dag(), time_ns);
    it = open_.find(task_id);
    if (it == open_.end()) return;
  }
  if (event.has_finished()) {
    absl::Status closed = it->second.writer->Close();
    if (!closed.ok()) spdlog::warn("recording of task {}: {}", task_id, closed.ToString());
    spdlog::info("recorded task {}: {} ({} messages, {} bytes)", task_id, PathFor(task_id),
                 it->second.writer->message_count(), it->second.writer->bytes_written());
    open_.erase(it);
    if (closed.ok()) finished_.insert(task_id);
  }
}

void McapTaskRecorder::OnMessage(const std::string& task_id, absl::string_view topic,
                                 const google::protobuf::Message& message) {
  const uint64_t time_ns = NowNs();
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = open_.find(task_id);
  if (it == open_.end()) return;
  const auto* observation = dynamic_cast<const common::v1::Observation*>(&message);
  if (topic != "/observation" || observation == nullptr) {
    WriteMessageLocked(task_id, it->second, std::string(topic), message, time_ns);
    return;
  }
  WriteMessageLocked(task_id, it->second, std::string(topic), WithoutPixels(*observation), time_ns);
  it = open_.find(task_id);
  if (it == open_.end()) return;
  WriteImagesLocked(task_id, it->second, message, time_ns);
}

absl::StatusOr<std::string> McapTaskRecorder::RecordingPath(const std::string& task_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (open_.count(task_id) != 0) {
    return absl::UnavailableError(absl::StrCat("task_id: the recording of ", task_id, " is still being written"));
  }
  const std::string path = PathFor(task_id);
  if (finished_.count(task_id) != 0 || std::filesystem::exists(path)) return path;
  return absl::NotFoundError(absl::StrCat("task_id: no recording of task ", task_id, " (recording off?)"));
}

}  // namespace exs2d::orchestrator::recording
