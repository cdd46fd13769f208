#include "tools/calibrate/cell_file_update.h"

#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace exs2d::calibrate {
namespace {

// A line that starts a top-level key or ends the block: not blank, not indented, not a comment.
bool IsTopLevel(absl::string_view line) {
  return !line.empty() && line[0] != ' ' && line[0] != '\t' && line[0] != '#';
}

// "  <key>: ..." for one of the calibrated keys.
bool IsCalibratedKey(absl::string_view line) {
  if (!absl::ConsumePrefix(&line, "  ") || absl::StartsWith(line, " ")) return false;
  for (const char* key : kCalibratedCameraKeys) {
    if (absl::StartsWith(line, absl::StrCat(key, ":"))) return true;
  }
  return false;
}

// A comment an earlier calibration wrote (CameraBlockYaml's "# exs2d_calibrate ..." and "# distortion ...").
bool IsCalibrationComment(absl::string_view line) {
  return absl::StartsWith(line, "  # exs2d_calibrate ") || absl::StartsWith(line, "  # distortion (k1");
}

}  // namespace

absl::StatusOr<std::string> ReplaceCameraBlock(absl::string_view cell_yaml, absl::string_view block) {
  std::vector<absl::string_view> new_lines = absl::StrSplit(block, '\n');
  while (!new_lines.empty() && new_lines.back().empty()) new_lines.pop_back();
  if (new_lines.empty() || new_lines.front() != "camera:") {
    return absl::InvalidArgumentError("camera block: must start with a `camera:` line");
  }
  new_lines.erase(new_lines.begin());
  for (absl::string_view line : new_lines) {
    if (!absl::StartsWith(line, "  ") || absl::StartsWith(line, "   ")) {
      return absl::InvalidArgumentError(
          absl::StrCat("camera block: \"", line, "\" is not indented by two spaces"));
    }
  }

  const bool ends_with_newline = absl::EndsWith(cell_yaml, "\n");
  std::vector<absl::string_view> lines = absl::StrSplit(cell_yaml, '\n');
  if (ends_with_newline) lines.pop_back();
  size_t start = lines.size();
  for (size_t i = 0; i < lines.size(); ++i) {
    absl::string_view line = absl::StripTrailingAsciiWhitespace(lines[i]);
    if (absl::StartsWith(line, "camera:")) {
      absl::string_view rest = absl::StripAsciiWhitespace(absl::StripPrefix(line, "camera:"));
      if (!rest.empty() && rest[0] != '#') {
        return absl::InvalidArgumentError(
            "cell file: `camera:` is written inline (flow style); make it a block mapping to update it in "
            "place");
      }
      start = i;
      break;
    }
  }
  if (start == lines.size()) return absl::InvalidArgumentError("cell file: no top-level `camera:` block");
  size_t end = start + 1;
  while (end < lines.size() && !IsTopLevel(lines[end])) ++end;
  for (size_t i = start + 1; i < end; ++i) {
    const absl::string_view line = lines[i];
    const size_t indent = line.find_first_not_of(' ');
    if (indent == absl::string_view::npos || line[indent] == '#') continue;
    if (indent != 2) {
      return absl::InvalidArgumentError(absl::StrCat("cell file line ", i + 1,
                                                     ": the `camera:` block is indented by ", indent,
                                                     " spaces; exs2d_calibrate updates a two-space one"));
    }
    break;
  }

  std::vector<absl::string_view> out(lines.begin(), lines.begin() + static_cast<std::ptrdiff_t>(start) + 1);
  out.insert(out.end(), new_lines.begin(), new_lines.end());
  for (size_t i = start + 1; i < end; ++i) {
    if (!IsCalibratedKey(lines[i]) && !IsCalibrationComment(lines[i])) out.push_back(lines[i]);
  }
  out.insert(out.end(), lines.begin() + static_cast<std::ptrdiff_t>(end), lines.end());
  return absl::StrCat(absl::StrJoin(out, "\n"), ends_with_newline ? "\n" : "");
}

}  // namespace exs2d::calibrate
