// RequestValidator and LimitTable over real project messages with small tables written here: every rule of
// the header (counts first, lengths, finiteness and ranges, enums, unknown fields, depth) and the table's
// own checks.
#include "common/validation/request_validator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "common/validation/limit_table.h"
#include "exs2d/common/v1/scene.pb.h"
#include "exs2d/common/v1/subtask.pb.h"
#include "exs2d/coordination/v1/coordination.pb.h"

namespace exs2d::validation {
namespace {

using ::exs2d::common::v1::SceneDescription;
using ::exs2d::common::v1::SceneObject;
using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

FieldLimit Count(size_t n) {
  FieldLimit limit;
  limit.max_count = n;
  return limit;
}
FieldLimit Bytes(size_t n) {
  FieldLimit limit;
  limit.max_bytes = n;
  return limit;
}
FieldLimit Range(double min, double max) {
  FieldLimit limit;
  limit.min = min;
  limit.max = max;
  return limit;
}

RequestValidator Validator(LimitTable::Entries entries, DefaultLimits defaults = {}) {
  absl::StatusOr<std::shared_ptr<const LimitTable>> table =
      LimitTable::Create(defaults, std::move(entries), /*require_all_keys=*/true);
  EXPECT_TRUE(table.ok()) << table.status();
  return RequestValidator(*table);
}

SceneObject Object(const std::string& id) {
  SceneObject object;
  object.set_id(id);
  object.set_category(exs2d::common::v1::OBJECT_CATEGORY_BLOCK);
  object.mutable_pose()->set_x_m(0.1);
  object.mutable_size_m()->set_x(0.04);
  object.mutable_size_m()->set_y(0.04);
  object.mutable_size_m()->set_z(0.04);
  return object;
}

TEST(RequestValidatorTest, AWellFormedMessagePasses) {
  SceneDescription scene;
  for (int i = 0; i < 3; ++i) *scene.add_objects() = Object("block_" + std::to_string(i));
  scene.set_text("three blocks");
  EXPECT_TRUE(Validator({{"exs2d.common.v1.SceneDescription.objects", Count(3)}}).Validate(scene).ok());
}

TEST(RequestValidatorTest, ACountIsCheckedBeforeAnyEntryIsLookedAt) {
  SceneDescription scene;
  *scene.add_objects() = Object("bad");
  scene.mutable_objects(0)->mutable_size_m()->set_x(kNaN);  // would be the error if entries were visited first
  for (int i = 0; i < 40000; ++i) scene.add_objects();
  absl::Status status = Validator({{"exs2d.common.v1.SceneDescription.objects", Count(128)}}).Validate(scene);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(), "objects: 40001 entries, at most 128 allowed");
}

TEST(RequestValidatorTest, UnlistedFieldsGetTheDefaultBounds) {
  DefaultLimits defaults;
  defaults.max_string_bytes = 10;
  defaults.max_repeated_count = 2;
  RequestValidator validator = Validator({}, defaults);
  SceneDescription scene;
  scene.set_text(std::string(11, 'x'));
  EXPECT_EQ(validator.Validate(scene).message(), "text: 11 bytes, at most 10 allowed");
  scene.set_text("ok");
  for (int i = 0; i < 3; ++i) *scene.add_objects() = Object("b");
  EXPECT_EQ(validator.Validate(scene).message(), "objects: 3 entries, at most 2 allowed");
}

TEST(RequestValidatorTest, StringBoundsNameTheElementPath) {
  SceneDescription scene;
  *scene.add_objects() = Object("ok");
  *scene.add_objects() = Object(std::string(200, 'x'));
  absl::Status status = Validator({{"exs2d.common.v1.SceneObject.id", Bytes(128)}}).Validate(scene);
  EXPECT_EQ(status.message(), "objects[1].id: 200 bytes, at most 128 allowed");
}

TEST(RequestValidatorTest, RepeatedStringElementsAreBounded) {
  exs2d::common::v1::Subtask subtask;
  subtask.add_predecessors("s1");
  subtask.add_predecessors(std::string(65, 's'));
  FieldLimit limit = Count(8);
  limit.max_bytes = 64;
  absl::Status status = Validator({{"exs2d.common.v1.Subtask.predecessors", limit}}).Validate(subtask);
  EXPECT_EQ(status.message(), "predecessors[1]: 65 bytes, at most 64 allowed");
}

TEST(RequestValidatorTest, EveryDoubleMustBeFiniteWithoutAnEntry) {
  RequestValidator validator = Validator({});
  for (double bad : {kNaN, kInf, -kInf}) {
    SceneDescription scene;
    for (int i = 0; i < 4; ++i) *scene.add_objects() = Object("b");
    scene.mutable_objects(3)->mutable_size_m()->set_x(bad);
    absl::Status status = validator.Validate(scene);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(status.message(), HasSubstr("objects[3].size_m.x: not finite ("));
  }
}

TEST(RequestValidatorTest, RepeatedDoublesAreCheckedPerElement) {
  exs2d::common::v1::JointTrajectoryPoint point;
  point.add_positions_rad(0.1);
  point.add_velocities_rad_per_s(0.0);
  point.add_velocities_rad_per_s(kNaN);
  EXPECT_EQ(Validator({}).Validate(point).message(), "velocities_rad_per_s[1]: not finite (nan)");
}

TEST(RequestValidatorTest, RangesAreInclusiveAndNamed) {
  RequestValidator validator =
      Validator({{"exs2d.common.v1.GroundedAction.object_height_m", Range(0, 2)}});
  exs2d::common::v1::GroundedAction action;
  action.set_object_height_m(2.0);
  EXPECT_TRUE(validator.Validate(action).ok());
  action.set_object_height_m(-1);
  EXPECT_EQ(validator.Validate(action).message(), "object_height_m: -1 is outside [0, 2]");
}

TEST(RequestValidatorTest, NonFiniteCanBeAllowedPerField) {
  FieldLimit limit;
  limit.allow_non_finite = true;
  exs2d::common::v1::GroundedAction action;
  action.set_confidence(kNaN);
  EXPECT_TRUE(Validator({{"exs2d.common.v1.GroundedAction.confidence", limit}}).Validate(action).ok());
  EXPECT_FALSE(Validator({}).Validate(action).ok());
}

TEST(RequestValidatorTest, AContextKeyBoundsAFieldOnlyThroughThatParent) {
  // Vector3.x must be >= 0 as a box size, but may be negative as a position.
  RequestValidator validator = Validator({{"exs2d.common.v1.Box.size_m.x", Range(0, 10)}});
  exs2d::common::v1::Box box;
  box.mutable_pose()->mutable_position_m()->set_x(-0.5);
  box.mutable_size_m()->set_x(0.1);
  EXPECT_TRUE(validator.Validate(box).ok());
  box.mutable_size_m()->set_x(-0.1);
  EXPECT_EQ(validator.Validate(box).message(), "size_m.x: -0.1 is outside [0, 10]");
}

TEST(RequestValidatorTest, UnknownEnumValuesAreRefused) {
  exs2d::coordination::v1::PlanRoundRequest request;
  request.set_allocation_mode(static_cast<exs2d::coordination::v1::AllocationMode>(99));
  EXPECT_EQ(Validator({}).Validate(request).message(), "allocation_mode: unknown AllocationMode value 99");
}

TEST(RequestValidatorTest, SmallUnknownFieldsAreStrippedLargeOnesRefused) {
  SceneDescription scene;
  *scene.add_objects() = Object("b");
  scene.mutable_objects(0)->GetReflection()->MutableUnknownFields(scene.mutable_objects(0))
      ->AddLengthDelimited(99, "newer client");
  RequestValidator validator = Validator({});
  ASSERT_TRUE(validator.Validate(scene).ok());
  EXPECT_TRUE(scene.objects(0).GetReflection()->GetUnknownFields(scene.objects(0)).empty());
  EXPECT_EQ(scene.objects(0).id(), "b");

  SceneDescription big;
  big.GetReflection()->MutableUnknownFields(&big)->AddLengthDelimited(99, std::string(6 << 20, 'x'));
  absl::Status status = validator.Validate(big);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("(request): 629146"));
  EXPECT_THAT(status.message(), HasSubstr("bytes of unknown fields (field numbers 99), at most 1024 allowed"));
  // Refused requests are left as they were (nothing half-stripped).
  EXPECT_FALSE(big.GetReflection()->GetUnknownFields(big).empty());
}

TEST(RequestValidatorTest, UnknownFieldsParsedFromTheWireAreSeen) {
  // What a hostile client sends: field 99 of a length-delimited 2 KiB blob after the known fields.
  SceneDescription scene;
  scene.set_text("t");
  std::string wire = scene.SerializeAsString();
  const int tag = (99 << 3) | 2;  // field 99, length-delimited; both varints take two bytes
  wire += static_cast<char>((tag & 0x7f) | 0x80);
  wire += static_cast<char>(tag >> 7);
  wire += static_cast<char>((2048 & 0x7f) | 0x80);
  wire += static_cast<char>(2048 >> 7);
  wire += std::string(2048, 'x');
  SceneDescription parsed;
  ASSERT_TRUE(parsed.ParseFromString(wire));
  EXPECT_THAT(Validator({}).Validate(parsed).message(), HasSubstr("bytes of unknown fields (field numbers 99)"));
}

TEST(RequestValidatorTest, DepthIsBounded) {
  DefaultLimits defaults;
  defaults.max_depth = 1;
  SceneDescription scene;
  *scene.add_objects() = Object("b");  // objects[0].pose is depth 2
  EXPECT_EQ(Validator({}, defaults).Validate(scene).message(), "objects[0].pose: nested deeper than 1 messages");
}

TEST(LimitTableTest, BrokenTablesAreRefused) {
  EXPECT_EQ(LimitTable::Create({}, {{"exs2d.common.v1.SceneDescription.objectz", Count(1)}}, true).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(LimitTable::Create({}, {{"exs2d.common.v1.SceneDescription.objectz", Count(1)}}, false).ok());
  EXPECT_FALSE(LimitTable::Create({}, {{"exs2d.common.v1.SceneDescription.text", Count(1)}}).ok());
  EXPECT_FALSE(LimitTable::Create({}, {{"exs2d.common.v1.SceneDescription.objects", Bytes(1)}}).ok());
  EXPECT_FALSE(LimitTable::Create({}, {{"exs2d.common.v1.SceneObject.id", Range(0, 1)}}).ok());
  EXPECT_FALSE(LimitTable::Create({}, {{"exs2d.common.v1.SceneObject.top_height_m", Range(2, 1)}}).ok());
  EXPECT_FALSE(LimitTable::Create({}, {{"exs2d.common.v1.SceneObject.id", Bytes(1)},
                                       {"exs2d.common.v1.SceneObject.id", Bytes(2)}})
                   .ok());
}

}  // namespace
}  // namespace exs2d::validation
