// A minimal MCAP reader for the recording tests: walks the records of a whole file and checks the framing
// (magic at both ends, record lengths, DataEnd CRC, footer offsets and summary CRC); expands each Chunk
// (zstd or uncompressed; its size and CRC checked) into the records it holds; checks that every
// MessageIndex entry points at a message of its channel and log time in the chunk before it, and that every
// summary ChunkIndex points at its chunk and message indexes with the right sizes. The node test
// (clients/node/test/recording.test.js) reads the same files with the real @mcap/core reader.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_RECORDING_TEST_MCAP_TEST_READER_H_
#define EXS2D_SERVICES_ORCHESTRATOR_RECORDING_TEST_MCAP_TEST_READER_H_

#include <zstd.h>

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
  uint64_t statistics_chunk_count = 0;
  int chunks = 0;                         // Chunk records in the data section
  std::vector<std::string> compressions;  // each chunk's
  uint64_t chunked_bytes = 0;             // uncompressed records in chunks
  uint64_t compressed_bytes = 0;          // their compressed size
  int message_index_entries = 0;
  int chunk_indexes = 0;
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
  // Chunks expanded in place; each MessageIndex checked against the chunk before it.
  std::vector<Record> logical;
  std::map<uint64_t, Record> chunk_at;  // chunk records by offset
  std::vector<Record> last_chunk_records;
  for (const Record& r : parsed.records) {
    if (r.opcode == 0x06) {
      const uint64_t uncompressed_size = ReadLe(r.content, 16, 8);
      const uint32_t crc = static_cast<uint32_t>(ReadLe(r.content, 24, 4));
      std::size_t p = 28;
      const std::string compression = ReadString(r.content, &p);
      const uint64_t size = ReadLe(r.content, p, 8);
      const std::string stored = r.content.substr(p + 8, size);
      std::string records;
      if (compression == "zstd") {
        records.resize(uncompressed_size);
        const size_t n = ZSTD_decompress(records.data(), records.size(), stored.data(), stored.size());
        if (ZSTD_isError(n) != 0 || n != uncompressed_size) {
          parsed.error = "chunk does not decompress to its uncompressed size";
          return parsed;
        }
      } else if (compression.empty()) {
        records = stored;
      } else {
        parsed.error = "unknown chunk compression " + compression;
        return parsed;
      }
      if (records.size() != uncompressed_size || (crc != 0 && Crc32(records) != crc)) {
        parsed.error = "chunk size or CRC mismatch";
        return parsed;
      }
      ++parsed.chunks;
      parsed.compressions.push_back(compression);
      parsed.chunked_bytes += records.size();
      parsed.compressed_bytes += stored.size();
      chunk_at[r.offset] = r;
      last_chunk_records.clear();
      for (std::size_t at = 0; at < records.size();) {
        const uint64_t length = at + 9 <= records.size() ? ReadLe(records, at + 1, 8) : UINT64_MAX;
        if (length > records.size() - at - 9) {
          parsed.error = "a chunk's record runs past the chunk";
          return parsed;
        }
        Record inner{static_cast<uint8_t>(records[at]), at, records.substr(at + 9, length)};
        if (inner.opcode != 0x03 && inner.opcode != 0x04 && inner.opcode != 0x05) {
          parsed.error = "a chunk holds a record other than Schema, Channel or Message";
          return parsed;
        }
        last_chunk_records.push_back(inner);
        logical.push_back(inner);
        at += 9 + length;
      }
    } else if (r.opcode == 0x07) {
      const uint16_t channel = static_cast<uint16_t>(ReadLe(r.content, 0, 2));
      const uint32_t bytes = static_cast<uint32_t>(ReadLe(r.content, 2, 4));
      for (std::size_t e = 6; e + 16 <= 6 + bytes; e += 16) {
        const uint64_t log_time = ReadLe(r.content, e, 8), offset = ReadLe(r.content, e + 8, 8);
        bool found = false;
        for (const Record& inner : last_chunk_records) {
          found =
              found || (inner.offset == offset && inner.opcode == 0x05 &&
                        ReadLe(inner.content, 0, 2) == channel && ReadLe(inner.content, 6, 8) == log_time);
        }
        if (!found) {
          parsed.error = "a message index entry points at no message of its channel and time";
          return parsed;
        }
        ++parsed.message_index_entries;
      }
      logical.push_back(r);
    } else {
      logical.push_back(r);
    }
  }
  for (const Record& r : parsed.records) {
    if (r.opcode != 0x08) continue;
    ++parsed.chunk_indexes;
    const uint64_t chunk_offset = ReadLe(r.content, 16, 8), chunk_length = ReadLe(r.content, 24, 8);
    auto chunk = chunk_at.find(chunk_offset);
    if (chunk == chunk_at.end() || chunk->second.content.size() + 9 != chunk_length) {
      parsed.error = "a chunk index points at no chunk of its length";
      return parsed;
    }
    const uint32_t map_bytes = static_cast<uint32_t>(ReadLe(r.content, 32, 4));
    for (std::size_t e = 36; e + 10 <= 36 + map_bytes; e += 10) {
      const uint64_t index_offset = ReadLe(r.content, e + 2, 8);
      bool found = false;
      for (const Record& m : parsed.records) {
        found = found || (m.offset == index_offset && m.opcode == 0x07 &&
                          ReadLe(m.content, 0, 2) == ReadLe(r.content, e, 2));
      }
      if (!found) {
        parsed.error = "a chunk index's message index offset points at no message index of its channel";
        return parsed;
      }
    }
  }
  bool in_data = true;
  for (const Record& r : logical) {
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
      parsed.statistics_chunk_count = ReadLe(r.content, 8 + 2 + 4 + 4 + 4, 4);
    }
  }
  return parsed;
}

}  // namespace exs2d::orchestrator::recording::testing

#endif  // EXS2D_SERVICES_ORCHESTRATOR_RECORDING_TEST_MCAP_TEST_READER_H_
