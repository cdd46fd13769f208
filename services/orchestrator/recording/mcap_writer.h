// Writes an MCAP file (https://mcap.dev/spec, major version 0), written from the specification: no MCAP
// library is packaged in Debian 12. By default the file is chunked and zstd-compressed, as Foxglove Studio
// and the mcap tools write and read it:
//
//   <magic> Header  [Chunk MessageIndex*]*  DataEnd(crc)
//   Schema* Channel* Statistics ChunkIndex*  SummaryOffset*  Footer(summary start, summary offset start, crc)
//   <magic>
//
// A Chunk holds Schema, Channel and Message records (each schema and channel before its first message),
// compressed as one zstd frame once its records reach Options::chunk_size_bytes (and at Close); after each
// chunk one MessageIndex per channel in it gives every message's log time and offset in the uncompressed
// records, and the summary's ChunkIndex records say where each chunk and its indexes are, so a reader can
// seek by time without decompressing the file. Options{.chunk_size_bytes = 0} writes the unchunked layout
// instead (records straight into the data section); compression kNone leaves chunks uncompressed.
// Memory: at most one chunk's records and its compressed copy are held.
//
// Records are <opcode u8><length u64><content>, little-endian; strings and byte arrays carry a u32 length
// prefix (message data runs to the end of its record; a chunk's records carry a u64 one). Schemas and
// channels are repeated in the summary section; Statistics holds counts (chunks too) and the time range.
// CRCs are CRC-32 (IEEE, as zlib's crc32) over the data section, over each chunk's uncompressed records and
// over the summary section.
//
//   auto writer = McapWriter::Open("/tmp/t.mcap", "exs2d");
//   uint16_t schema = (*writer)->AddSchema("exs2d.orchestrator.v1.TaskEvent", "protobuf", descriptor_set);
//   uint16_t channel = (*writer)->AddChannel(schema, "/events", "protobuf");
//   (*writer)->WriteMessage(channel, log_time_ns, log_time_ns, serialized);
//   (*writer)->Close();
//
// Times are nanoseconds since the Unix epoch. Status codes: Open -> INTERNAL when the file cannot be created,
// INVALID_ARGUMENT for a zstd level outside 1..19 or a chunk size above 64 MiB; AddChannel / WriteMessage ->
// INVALID_ARGUMENT for an unknown schema or channel id; any write or compression failure -> INTERNAL naming
// the path; FAILED_PRECONDITION after Close.
//
// Thread-safety: not thread-safe; one writer per file, used by one thread at a time (the recorder locks).
#ifndef EXS2D_SERVICES_ORCHESTRATOR_RECORDING_MCAP_WRITER_H_
#define EXS2D_SERVICES_ORCHESTRATOR_RECORDING_MCAP_WRITER_H_

#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::orchestrator::recording {

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32); `previous` continues an earlier run.
uint32_t Crc32(absl::string_view bytes, uint32_t previous = 0);

class McapWriter final {
 public:
  enum class Compression { kNone, kZstd };
  struct Options {
    uint64_t chunk_size_bytes = 1 << 20;  // Uncompressed records per chunk; 0 = unchunked.
    Compression compression = Compression::kZstd;
    int zstd_level = 3;  // 1..19: zstd's default level; higher is smaller and slower.
  };

  static absl::StatusOr<std::unique_ptr<McapWriter>> Open(const std::string& path, absl::string_view library,
                                                          const Options& options);
  static absl::StatusOr<std::unique_ptr<McapWriter>> Open(const std::string& path,
                                                          absl::string_view library) {
    return Open(path, library, Options());
  }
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

  uint64_t bytes_written() const { return offset_; }  // Buffered chunk records not counted until flushed.
  uint64_t message_count() const { return message_count_; }
  uint64_t chunk_count() const { return chunk_indexes_.size(); }

 private:
  struct Schema {
    std::string name, encoding, data;
  };
  struct Channel {
    uint16_t schema_id;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
  };

  // Where a chunk and its message indexes lie (the summary's ChunkIndex record).
  struct ChunkIndex {
    uint64_t start_time = 0, end_time = 0;
    uint64_t chunk_offset = 0, chunk_length = 0;
    std::map<uint16_t, uint64_t> message_index_offsets;
    uint64_t message_index_length = 0;
    uint64_t compressed_size = 0, uncompressed_size = 0;
  };

  McapWriter() = default;
  void WriteRecord(uint8_t opcode, const std::string& content, uint32_t* crc);
  // A Schema, Channel or Message record: into the open chunk (flushed when full), or the data section.
  absl::Status WriteDataRecord(uint8_t opcode, const std::string& content);
  absl::Status FlushChunk();
  std::string CompressionName() const;
  static std::string SchemaContent(uint16_t id, const Schema& schema);
  static std::string ChannelContent(uint16_t id, const Channel& channel);
  absl::Status Check() const;

  std::string path_;
  Options options_;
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
  // The open chunk: its uncompressed records, its messages' time range and (log time, offset) per channel.
  std::string chunk_;
  bool chunk_has_messages_ = false;
  uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_messages_;
  std::vector<ChunkIndex> chunk_indexes_;
};

}  // namespace exs2d::orchestrator::recording

#endif  // EXS2D_SERVICES_ORCHESTRATOR_RECORDING_MCAP_WRITER_H_
