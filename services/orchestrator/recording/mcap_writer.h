// Writes an MCAP file (https://mcap.dev/spec, major version 0), written from the specification: no MCAP library
// is packaged in Debian 12. The layout is the simplest valid one, unchunked and uncompressed:
//
//   <magic> Header  [Schema | Channel | Message]*  DataEnd(crc)  Schema* Channel* Statistics  SummaryOffset*
//   Footer(summary start, summary offset start, summary crc) <magic>
//
// Records are <opcode u8><length u64><content>, little-endian; strings and byte arrays carry a u32 length
// prefix (message data runs to the end of its record). Schemas and channels are written to the data section
// before their first use and repeated in the summary section; Statistics holds counts and the time range.
// CRCs are CRC-32 (IEEE, as zlib's crc32) over the data section and over the summary section.
//
//   auto writer = McapWriter::Open("/tmp/t.mcap", "exs2d");
//   uint16_t schema = (*writer)->AddSchema("exs2d.orchestrator.v1.TaskEvent", "protobuf", descriptor_set);
//   uint16_t channel = (*writer)->AddChannel(schema, "/events", "protobuf");
//   (*writer)->WriteMessage(channel, log_time_ns, log_time_ns, serialized);
//   (*writer)->Close();
//
// Times are nanoseconds since the Unix epoch. Status codes: Open -> INTERNAL when the file cannot be created;
// AddChannel / WriteMessage -> INVALID_ARGUMENT for an unknown schema or channel id; any write failure ->
// INTERNAL naming the path; FAILED_PRECONDITION after Close.
//
// Thread-safety: not thread-safe; one writer per file, used by one thread at a time (the recorder locks).
#ifndef EXS2D_SERVICES_ORCHESTRATOR_RECORDING_MCAP_WRITER_H_
#define EXS2D_SERVICES_ORCHESTRATOR_RECORDING_MCAP_WRITER_H_

#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::orchestrator::recording {

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32); `previous` continues an earlier run.
uint32_t Crc32(absl::string_view bytes, uint32_t previous = 0);

class McapWriter final {
 public:
  static absl::StatusOr<std::unique_ptr<McapWriter>> Open(const std::string& path, absl::string_view library);
  ~McapWriter();  // Closes if Close was not called (errors are lost then).

  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids start at 1 (0 means "no schema" in the spec).
  absl::StatusOr<uint16_t> AddSchema(absl::string_view name, absl::string_view encoding, absl::string_view data);
  // `schema_id` 0 for a schemaless channel.
  absl::StatusOr<uint16_t> AddChannel(uint16_t schema_id, absl::string_view topic,
                                      absl::string_view message_encoding,
                                      const std::map<std::string, std::string>& metadata = {});
  absl::Status WriteMessage(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns,
                            absl::string_view data);

  // Writes the summary and footer and closes the file.
  absl::Status Close();

  uint64_t bytes_written() const { return offset_; }
  uint64_t message_count() const { return message_count_; }

 private:
  struct Schema {
    std::string name, encoding, data;
  };
  struct Channel {
    uint16_t schema_id;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
  };

  McapWriter() = default;
  void WriteRecord(uint8_t opcode, const std::string& content, uint32_t* crc);
  static std::string SchemaContent(uint16_t id, const Schema& schema);
  static std::string ChannelContent(uint16_t id, const Channel& channel);
  absl::Status Check() const;

  std::string path_;
  std::ofstream out_;
  bool closed_ = false;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::map<uint16_t, uint64_t> channel_message_counts_;
  uint64_t message_count_ = 0;
  uint64_t first_time_ = 0;
  uint64_t last_time_ = 0;
};

}  // namespace exs2d::orchestrator::recording

#endif  // EXS2D_SERVICES_ORCHESTRATOR_RECORDING_MCAP_WRITER_H_
