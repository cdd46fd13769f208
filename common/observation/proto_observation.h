// The exs2d.common.v1 Image / Observation messages <-> decoded OpenCV images with validation. Every service
// that produces or reads observations (arm gateway, grounding, subtask generator) goes through here, so a
// malformed observation gets the same INVALID_ARGUMENT, naming the field, everywhere.
//
// Units: depth in meters (CV_32FC1, 0 = invalid); color RGB order (CV_8UC3). Camera pose: the optical frame
// (x right, y down, z forward) in the world frame.
// Thread-safety: free functions, no state.
#ifndef EXS2D_COMMON_OBSERVATION_PROTO_OBSERVATION_H_
#define EXS2D_COMMON_OBSERVATION_PROTO_OBSERVATION_H_

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/image/encoded_image.h"
#include "common/observation/rgbd_observation.h"
#include "exs2d/common/v1/image.pb.h"

namespace exs2d::observation {

// proto enum <-> codec enum. INVALID_ARGUMENT "<field>: ..." for UNSPECIFIED or an unknown value.
absl::StatusOr<ImageEncoding> FromProto(common::v1::ImageEncoding encoding, absl::string_view field);
common::v1::ImageEncoding ToProto(ImageEncoding encoding);

// Decodes and checks an observation: both images present, same size as the intrinsics, finite positive
// focal lengths, principal point inside the image, a valid camera pose. `field` prefixes messages
// ("observation").
absl::StatusOr<RgbdObservation> Decode(const common::v1::Observation& observation, absl::string_view field,
                                       const ImageLimits& limits = {});
// Decodes only the color image (for consumers that ignore depth, e.g. a VLM proxy).
absl::StatusOr<cv::Mat> DecodeColor(const common::v1::Observation& observation, absl::string_view field,
                                    const ImageLimits& limits = {});

// Encodes an observation with the given encodings (color: JPEG, PNG or RAW_RGB8; depth: RAW_DEPTH_F32,
// RAW_DEPTH_U16_MM or PNG).
absl::StatusOr<common::v1::Observation> Encode(const RgbdObservation& observation,
                                               ImageEncoding color_encoding, ImageEncoding depth_encoding,
                                               int jpeg_quality = 90);

}  // namespace exs2d::observation

#endif  // EXS2D_COMMON_OBSERVATION_PROTO_OBSERVATION_H_
