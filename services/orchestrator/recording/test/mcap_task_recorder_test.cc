#include "services/orchestrator/recording/mcap_task_recorder.h"

#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/unknown_field_set.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "common/image/image_codec.h"
#include "exs2d/common/v1/image.pb.h"
#include "services/orchestrator/recording/test/mcap_test_reader.h"

namespace exs2d::orchestrator::recording {
namespace {

v1::TaskEvent Event(const std::string& task_id, uint64_t sequence) {
  v1::TaskEvent event;
  event.set_task_id(task_id);
  event.set_sequence(sequence);
  event.mutable_time()->set_seconds(1700000000 + static_cast<int64_t>(sequence));
  return event;
}

class McapTaskRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/recorder_test";
    std::filesystem::remove_all(dir_);
    auto recorder = McapTaskRecorder::Create(dir_);
    ASSERT_TRUE(recorder.ok()) << recorder.status();
    recorder_ = *recorder;
  }
  std::string dir_;
  std::shared_ptr<McapTaskRecorder> recorder_;
};

TEST_F(McapTaskRecorderTest, RecordsEventsPlanObservationAndImagesOfOneTask) {
  v1::TaskEvent accepted = Event("t-1", 1);
  accepted.mutable_accepted()->set_instruction("put the blocks in the bowls");
  recorder_->OnEvent(accepted);
  EXPECT_EQ(recorder_->RecordingPath("t-1").status().code(), absl::StatusCode::kUnavailable);

  common::v1::Observation observation;
  std::string pixels;
  for (int i = 0; i < 4 * 3 * 3; ++i) pixels.push_back(static_cast<char>(i * 7));
  observation.mutable_color()->set_width(4);
  observation.mutable_color()->set_height(3);
  observation.mutable_color()->set_encoding(common::v1::IMAGE_ENCODING_RAW_RGB8);
  observation.mutable_color()->set_data(pixels);
  observation.mutable_depth()->set_width(2);
  observation.mutable_depth()->set_height(1);
  observation.mutable_depth()->set_encoding(common::v1::IMAGE_ENCODING_RAW_DEPTH_F32);
  observation.mutable_depth()->set_data(std::string(8, '\0'));
  recorder_->OnMessage("t-1", "/observation", observation);
  recorder_->OnMessage("t-other", "/observation", observation);  // not recording: ignored

  v1::TaskEvent generated = Event("t-1", 2);
  generated.mutable_subtasks_generated()->mutable_dag()->add_subtasks()->set_id("s1");
  recorder_->OnEvent(generated);
  v1::TaskEvent finished = Event("t-1", 3);
  finished.mutable_finished()->set_status(v1::TASK_STATUS_SUCCEEDED);
  recorder_->OnEvent(finished);
  recorder_->OnMessage("t-1", "/observation", observation);  // after the end: ignored

  absl::StatusOr<std::string> path = recorder_->RecordingPath("t-1");
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_EQ(*path, dir_ + "/t-1.mcap");
  const testing::ParsedMcap parsed = testing::ParseMcap(*path);
  ASSERT_EQ(parsed.error, "");
  std::map<std::string, std::string> schema_of_topic;
  for (const auto& [channel, topic] : parsed.channel_topics) {
    schema_of_topic[topic] = parsed.schema_names.at(parsed.channel_schemas.at(channel));
  }
  EXPECT_EQ(schema_of_topic["/events"], "exs2d.orchestrator.v1.TaskEvent");
  EXPECT_EQ(schema_of_topic["/subtasks"], "exs2d.common.v1.SubtaskDag");
  EXPECT_EQ(schema_of_topic["/observation"], "exs2d.common.v1.Observation");
  EXPECT_EQ(schema_of_topic["/camera/color"], "foxglove.CompressedImage");
  EXPECT_EQ(schema_of_topic["/camera/depth"], "foxglove.RawImage");
  // The colour is stored once, as a lossless PNG on /camera/color; /observation keeps the rest.
  google::protobuf::UnknownFieldSet image;
  ASSERT_TRUE(image.ParseFromString(parsed.messages_by_topic.at("/camera/color").at(0)));
  std::map<int, std::string> image_fields;
  for (int i = 0; i < image.field_count(); ++i) {
    if (image.field(i).type() == google::protobuf::UnknownField::TYPE_LENGTH_DELIMITED) {
      image_fields[image.field(i).number()] = image.field(i).length_delimited();
    }
  }
  EXPECT_EQ(image_fields[3], "png");
  EncodedImage png;
  png.width = 4;
  png.height = 3;
  png.encoding = ImageEncoding::kPng;
  png.data = image_fields[2];
  absl::StatusOr<cv::Mat> decoded = DecodeColorImage(png);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  ASSERT_EQ(decoded->cols, 4);
  ASSERT_EQ(decoded->rows, 3);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(decoded->data), decoded->total() * decoded->elemSize()),
            pixels);
  common::v1::Observation recorded;
  ASSERT_TRUE(recorded.ParseFromString(parsed.messages_by_topic.at("/observation").at(0)));
  EXPECT_EQ(recorded.color().width(), 4u);
  EXPECT_EQ(recorded.color().encoding(), common::v1::IMAGE_ENCODING_RAW_RGB8);
  EXPECT_TRUE(recorded.color().data().empty());
  EXPECT_TRUE(recorded.depth().data().empty());
  ASSERT_EQ(parsed.messages_by_topic.at("/events").size(), 3u);
  v1::TaskEvent first;
  ASSERT_TRUE(first.ParseFromString(parsed.messages_by_topic.at("/events")[0]));
  EXPECT_EQ(first.accepted().instruction(), "put the blocks in the bowls");
  EXPECT_EQ(parsed.messages_by_topic.at("/observation").size(), 1u);
  EXPECT_EQ(parsed.statistics_message_count, 7u);  // 3 events, 1 dag, 1 observation, 2 images
  EXPECT_EQ(recorder_->RecordingPath("t-never").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(McapTaskRecorderTest, SchemasAreDescriptorSetsWithImportsFirst) {
  google::protobuf::FileDescriptorSet set;
  ASSERT_TRUE(set.ParseFromString(FileDescriptorSetOf(v1::TaskEvent::descriptor())));
  ASSERT_GT(set.file_size(), 1);
  EXPECT_EQ(set.file(set.file_size() - 1).name(), "exs2d/orchestrator/v1/orchestrator.proto");
  std::set<std::string> seen;
  for (const auto& file : set.file()) {
    for (const std::string& dependency : file.dependency()) EXPECT_TRUE(seen.count(dependency)) << dependency;
    seen.insert(file.name());
  }
}

TEST_F(McapTaskRecorderTest, TaskIdsBecomeSafeFileNamesAndAnEmptyDirIsRefused) {
  EXPECT_EQ(recorder_->PathFor("../evil/id"), dir_ + "/.._evil_id.mcap");
  EXPECT_EQ(McapTaskRecorder::Create("").status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::orchestrator::recording
