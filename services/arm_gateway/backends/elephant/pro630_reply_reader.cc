#include "services/arm_gateway/backends/elephant/pro630_reply_reader.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace exs2d::arm_gateway::elephant {

Pro630ReplyReader::Pro630ReplyReader(absl::string_view command_name, ReplyShape shape)
    : marker_(absl::StrCat(command_name, ":")), shape_(shape) {}

Pro630ReplyReader::State Pro630ReplyReader::Append(absl::string_view bytes) {
  if (state_ == State::kComplete) {
    discarded_bytes_ += bytes.size();
    return state_;
  }
  if (!synced_) {
    pending_.append(bytes.data(), bytes.size());
    const size_t at = pending_.find(marker_);
    if (at == std::string::npos) {
      // Keep a tail that could be the start of the marker split across segments.
      const size_t keep = std::min(pending_.size(), marker_.size() - 1);
      discarded_bytes_ += pending_.size() - keep;
      pending_.erase(0, pending_.size() - keep);
      return state_;
    }
    discarded_bytes_ += at;
    value_ = pending_.substr(at + marker_.size());
    pending_.clear();
    synced_ = true;
  } else {
    value_.append(bytes.data(), bytes.size());
  }
  Evaluate();
  return state_;
}

void Pro630ReplyReader::Evaluate() {
  if (value_.empty()) {
    state_ = State::kIncomplete;
    return;
  }
  if (value_.front() == '[') {
    const size_t close = value_.find(']');
    if (close == std::string::npos) {
      state_ = State::kIncomplete;
      return;
    }
    discarded_bytes_ += value_.size() - (close + 1);
    value_.erase(close + 1);
    state_ = State::kComplete;
    return;
  }
  if (shape_ == ReplyShape::kFlag && value_.front() >= '0' && value_.front() <= '9') {
    discarded_bytes_ += value_.size() - 1;
    value_.erase(1);
    state_ = State::kComplete;
    return;
  }
  state_ = State::kNeedsQuiet;
}

}  // namespace exs2d::arm_gateway::elephant
