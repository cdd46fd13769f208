// A minimal MCAP reader for the recording tests: walks the records of a whole file and checks the framing
// (magic at both ends, record lengths, DataEnd CRC, footer offsets and summary CRC). The node test
// (clients/node/test/recording.test.js) reads the same files with the real @mcap/core reader.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_RECORDING_TEST_MCAP_TEST_READER_H_
#define EXS2D_SERVICES_ORCHESTRATOR_RECORDING_TEST_MCAP_TEST_READER_H_

#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "services/orchestrator/recording/mcap_writer.h"

namespace exs2d::orchestrator::recording::testing {

struct Record {
  uint8_t opcode;
  uint64_t offset;  // of the opcode byte
  std::string content;
};

struct ParsedMcap {
  std::string error;  // empty when the framing is valid
  std::vector<Record> records;
  std::map<uint16_t, std::string> schema_names;      // data-section schemas
  std::map<uint16_t, std::string> channel_topics;    // data-section channels
  std::map<uint16_t, uint16_t> channel_schemas;
  std::map<std::string, std::vector<std::string>> messages_by_topic;  // message data
  uint64_t statistics_message_count = 0;
};

inline uint64_t ReadLe(const std::string& s, std::size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(s[at + i]);
  return v;
}

inline std::string ReadString(const std::string& s, std::size_t* at) {
  const uint32_t n = static_cast<uint32_t>(ReadLe(s, *at, 4));
  std::string out = s.substr(*at + 4, n);
  *at += 4 + n;
  return out;
}

inline ParsedMcap ParseMcap(const std::string& path) {
  ParsedMcap parsed;
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string file = buffer.str();
  const std::string magic("\x89MCAP0\r\n", 8);
  if (file.size() < 16 || file.substr(0, 8) != magic || file.substr(file.size() - 8) != magic) {
    parsed.error = "bad magic";
    return parsed;
  }
  std::size_t at = 8;
  uint64_t data_end_offset = 0;
  while (at < file.size() - 8) {
    if (at + 9 > file.size() - 8) {
      parsed.error = "truncated record header";
      return parsed;
    }
    Record record{static_cast<uint8_t>(file[at]), at, ""};
    const uint64_t length = ReadLe(file, at + 1, 8);
    if (at + 9 + length > file.size() - 8) {
      parsed.error = "record runs past the end";
      return parsed;
    }
    record.content = file.substr(at + 9, length);
    if (record.opcode == 0x0F) data_end_offset = at;
    parsed.records.push_back(record);
    at += 9 + length;
  }
  if (parsed.records.empty() || parsed.records.front().opcode != 0x01 || parsed.records.back().opcode != 0x02) {
    parsed.error = "first record is not Header or last is not Footer";
    return parsed;
  }
  // DataEnd CRC covers every byte before the DataEnd record.
  for (const Record& r : parsed.records) {
    if (r.opcode != 0x0F) continue;
    const uint32_t crc = static_cast<uint32_t>(ReadLe(r.content, 0, 4));
    if (crc != Crc32(absl::string_view(file.data(), data_end_offset))) {
      parsed.error = "data section CRC mismatch";
      return parsed;
    }
  }
  const Record& footer = parsed.records.back();
  const uint64_t summary_start = ReadLe(footer.content, 0, 8);
  const uint64_t summary_offset_start = ReadLe(footer.content, 8, 8);
  const uint32_t summary_crc = static_cast<uint32_t>(ReadLe(footer.content, 16, 4));
  bool summary_ok = false, offsets_ok = summary_offset_start == 0;
  for (const Record& r : parsed.records) {
    if (r.offset == summary_start) summary_ok = true;
    if (r.offset == summary_offset_start && r.opcode == 0x0E) offsets_ok = true;
  }
  if (!summary_ok || !offsets_ok) {
    parsed.error = "footer offsets do not point at records";
    return parsed;
  }
  const std::size_t crc_end = footer.offset + 9 + 16;
  if (Crc32(absl::string_view(file.data() + summary_start, crc_end - summary_start)) != summary_crc) {
    parsed.error = "summary CRC mismatch";
    return parsed;
  }
  bool in_data = true;
  for (const Record& r : parsed.records) {
    if (r.opcode == 0x0F) in_data = false;
    std::size_t p = 0;
    if (r.opcode == 0x03 && in_data) {
      const uint16_t id = static_cast<uint16_t>(ReadLe(r.content, 0, 2));
      p = 2;
      parsed.schema_names[id] = ReadString(r.content, &p);
    } else if (r.opcode == 0x04 && in_data) {
      const uint16_t id = static_cast<uint16_t>(ReadLe(r.content, 0, 2));
      parsed.channel_schemas[id] = static_cast<uint16_t>(ReadLe(r.content, 2, 2));
      p = 4;
      parsed.channel_topics[id] = ReadString(r.content, &p);
    } else if (r.opcode == 0x05) {
      const uint16_t channel = static_cast<uint16_t>(ReadLe(r.content, 0, 2));
      parsed.messages_by_topic[parsed.channel_topics[channel]].push_back(r.content.substr(22));
    } else if (r.opcode == 0x0B) {
      parsed.statistics_message_count = ReadLe(r.content, 0, 8);
    }
  }
  return parsed;
}

}  // namespace exs2d::orchestrator::recording::testing

#endif  // EXS2D_SERVICES_ORCHESTRATOR_RECORDING_TEST_MCAP_TEST_READER_H_
