// The observation as the image part of a chat message: a base64 JPEG data URL. JPEG input is passed through
// (its header is checked against width/height without decoding); PNG and RAW_RGB8 are encoded as JPEG.
// Pure function, thread-safe. Errors: INVALID_ARGUMENT naming `image.*` for sizes that disagree, corrupt data
// or an encoding that is not colour.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_IMAGE_DATA_URL_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_IMAGE_DATA_URL_H_

#include <string>

#include "absl/status/statusor.h"
#include "common/image/encoded_image.h"

namespace exs2d::subtask {

// "data:image/jpeg;base64,...".
absl::StatusOr<std::string> JpegDataUrl(const EncodedImage& image, int jpeg_quality);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_IMAGE_DATA_URL_H_
