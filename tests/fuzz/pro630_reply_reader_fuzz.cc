// libFuzzer target: the Pro 630 reply reader fed arbitrary controller bytes in arbitrary segment sizes. The
// first byte picks the reply shape and the command; the next ones the segment lengths. Checks: no crash; once
// complete the reader stays complete and its value never grows past what was fed.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "services/arm_gateway/backends/elephant/pro630_reply_reader.h"

using exs2d::arm_gateway::elephant::Pro630ReplyReader;
using exs2d::arm_gateway::elephant::ReplyShape;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  static const char* const kCommands[] = {"get_angles", "state_check", "set_angles", "check_running",
                                          "wait_command_done", "get_coords"};
  const ReplyShape shape = (data[0] & 1) ? ReplyShape::kFlag : ReplyShape::kBracketed;
  Pro630ReplyReader reader(kCommands[(data[0] >> 1) % 6], shape);
  size_t position = 2;
  const size_t step = 1 + data[1] % 64;
  size_t fed = 0;
  while (position < size) {
    const size_t n = std::min(step, size - position);
    const Pro630ReplyReader::State before = reader.state();
    const Pro630ReplyReader::State state =
        reader.Append(absl::string_view(reinterpret_cast<const char*>(data + position), n));
    fed += n;
    position += n;
    if (before == Pro630ReplyReader::State::kComplete && state != Pro630ReplyReader::State::kComplete) std::abort();
    if (reader.value().size() > fed) std::abort();
  }
  return 0;
}
