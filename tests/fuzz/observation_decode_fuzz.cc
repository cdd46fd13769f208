// libFuzzer target: an exs2d.common.v1.Observation from the wire (as grounding and the subtask generator get
// it), decoded and checked by common/observation. Checks: no crash, no exception escapes.
#include <cstddef>
#include <cstdint>

#include "common/observation/proto_observation.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  exs2d::common::v1::Observation observation;
  if (!observation.ParseFromArray(data, static_cast<int>(size))) return 0;
  exs2d::ImageLimits limits;
  limits.max_pixels = 1 << 20;
  limits.max_bytes = 1 << 22;
  exs2d::observation::Decode(observation, "observation", limits).status().IgnoreError();
  exs2d::observation::DecodeColor(observation, "observation", limits).status().IgnoreError();
  return 0;
}
