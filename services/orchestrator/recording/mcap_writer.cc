#include "services/orchestrator/recording/mcap_writer.h"

#include <zstd.h>

#include <algorithm>
#include <array>
#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::orchestrator::recording {
namespace {

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

void PutU16(std::string* out, uint16_t v) {
  for (int i = 0; i < 2; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void PutU32(std::string* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void PutU64(std::string* out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void PutString(std::string* out, absl::string_view s) {
  PutU32(out, static_cast<uint32_t>(s.size()));
  out->append(s.data(), s.size());
}
void PutRecord(std::string* out, uint8_t opcode, absl::string_view content) {
  out->push_back(static_cast<char>(opcode));
  PutU64(out, content.size());
  out->append(content.data(), content.size());
}

constexpr uint64_t kMaxChunkSizeBytes = uint64_t{64} << 20;

const std::array<uint32_t, 256>& CrcTable() {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

}  // namespace

uint32_t Crc32(absl::string_view bytes, uint32_t previous) {
  uint32_t c = previous ^ 0xFFFFFFFFu;
  for (const char byte : bytes) c = CrcTable()[(c ^ static_cast<uint8_t>(byte)) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

absl::StatusOr<std::unique_ptr<McapWriter>> McapWriter::Open(const std::string& path,
                                                             absl::string_view library,
                                                             const Options& options) {
  if (options.chunk_size_bytes > kMaxChunkSizeBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("chunk_size_bytes: at most ", kMaxChunkSizeBytes, ", got ", options.chunk_size_bytes));
  }
  if (options.compression == Compression::kZstd && (options.zstd_level < 1 || options.zstd_level > 19)) {
    return absl::InvalidArgumentError(absl::StrCat("zstd_level: must be in 1..19, got ", options.zstd_level));
  }
  std::unique_ptr<McapWriter> writer(new McapWriter());
  writer->path_ = path;
  writer->options_ = options;
  writer->out_.open(path, std::ios::binary | std::ios::trunc);
  if (!writer->out_) return absl::InternalError(absl::StrCat("recording: cannot create '", path, "'"));
  const std::string magic(kMagic, sizeof(kMagic));
  writer->out_.write(magic.data(), static_cast<std::streamsize>(magic.size()));
  writer->offset_ = magic.size();
  writer->data_crc_ = Crc32(magic);
  std::string header;
  PutString(&header, "");  // profile: none (protobuf messages, no ROS profile)
  PutString(&header, library);
  writer->WriteRecord(kHeader, header, &writer->data_crc_);
  if (absl::Status status = writer->Check(); !status.ok()) return status;
  return writer;
}

std::string McapWriter::CompressionName() const {
  return options_.compression == Compression::kZstd ? "zstd" : "";
}

absl::Status McapWriter::WriteDataRecord(uint8_t opcode, const std::string& content) {
  if (options_.chunk_size_bytes == 0) {
    WriteRecord(opcode, content, &data_crc_);
    return Check();
  }
  PutRecord(&chunk_, opcode, content);
  return chunk_.size() >= options_.chunk_size_bytes ? FlushChunk() : absl::OkStatus();
}

absl::Status McapWriter::FlushChunk() {
  if (chunk_.empty()) return absl::OkStatus();
  std::string records;
  if (options_.compression == Compression::kZstd) {
    records.resize(ZSTD_compressBound(chunk_.size()));
    const size_t size =
        ZSTD_compress(records.data(), records.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(size) != 0) {
      return absl::InternalError(
          absl::StrCat("recording: zstd compression for '", path_, "' failed: ", ZSTD_getErrorName(size)));
    }
    records.resize(size);
  } else {
    records = chunk_;
  }
  ChunkIndex index;
  index.start_time = chunk_has_messages_ ? chunk_start_time_ : 0;
  index.end_time = chunk_has_messages_ ? chunk_end_time_ : 0;
  index.compressed_size = records.size();
  index.uncompressed_size = chunk_.size();
  std::string content;
  PutU64(&content, index.start_time);
  PutU64(&content, index.end_time);
  PutU64(&content, chunk_.size());
  PutU32(&content, Crc32(chunk_));
  PutString(&content, CompressionName());
  PutU64(&content, records.size());
  content.append(records);
  index.chunk_offset = offset_;
  WriteRecord(kChunk, content, &data_crc_);
  index.chunk_length = offset_ - index.chunk_offset;
  const uint64_t indexes_start = offset_;
  for (auto& [channel, messages] : chunk_messages_) {
    std::sort(messages.begin(), messages.end());  // by log time (then offset), as readers expect
    std::string entries;
    for (const auto& [log_time, at] : messages) {
      PutU64(&entries, log_time);
      PutU64(&entries, at);
    }
    std::string message_index;
    PutU16(&message_index, channel);
    PutString(&message_index, entries);  // an array is its byte length, then the tuples
    index.message_index_offsets[channel] = offset_;
    WriteRecord(kMessageIndex, message_index, &data_crc_);
  }
  index.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_messages_.clear();
  chunk_has_messages_ = false;
  return Check();
}

McapWriter::~McapWriter() {
  if (!closed_) Close().IgnoreError();
}

absl::Status McapWriter::Check() const {
  if (!out_) return absl::InternalError(absl::StrCat("recording: write to '", path_, "' failed"));
  return absl::OkStatus();
}

void McapWriter::WriteRecord(uint8_t opcode, const std::string& content, uint32_t* crc) {
  std::string prefix;
  prefix.push_back(static_cast<char>(opcode));
  PutU64(&prefix, content.size());
  out_.write(prefix.data(), static_cast<std::streamsize>(prefix.size()));
  out_.write(content.data(), static_cast<std::streamsize>(content.size()));
  offset_ += prefix.size() + content.size();
  if (crc != nullptr) *crc = Crc32(content, Crc32(prefix, *crc));
}

std::string McapWriter::SchemaContent(uint16_t id, const Schema& schema) {
  std::string content;
  PutU16(&content, id);
  PutString(&content, schema.name);
  PutString(&content, schema.encoding);
  PutString(&content, schema.data);  // u32 length + bytes, as a string
  return content;
}

std::string McapWriter::ChannelContent(uint16_t id, const Channel& channel) {
  std::string content;
  PutU16(&content, id);
  PutU16(&content, channel.schema_id);
  PutString(&content, channel.topic);
  PutString(&content, channel.message_encoding);
  std::string map;
  for (const auto& [key, value] : channel.metadata) {
    PutString(&map, key);
    PutString(&map, value);
  }
  PutString(&content, map);  // a map is its byte length, then the pairs
  return content;
}

absl::StatusOr<uint16_t> McapWriter::AddSchema(absl::string_view name, absl::string_view encoding,
                                                absl::string_view data) {
  if (closed_) return absl::FailedPreconditionError("recording: writer closed");
  const uint16_t id = static_cast<uint16_t>(schemas_.size() + 1);
  Schema& schema = schemas_[id];
  schema = Schema{std::string(name), std::string(encoding), std::string(data)};
  if (absl::Status status = WriteDataRecord(kSchema, SchemaContent(id, schema)); !status.ok()) return status;
  return id;
}

absl::StatusOr<uint16_t> McapWriter::AddChannel(uint16_t schema_id, absl::string_view topic,
                                                 absl::string_view message_encoding,
                                                 const std::map<std::string, std::string>& metadata) {
  if (closed_) return absl::FailedPreconditionError("recording: writer closed");
  if (schema_id != 0 && schemas_.count(schema_id) == 0) {
    return absl::InvalidArgumentError(absl::StrCat("schema_id: no schema ", schema_id));
  }
  const uint16_t id = static_cast<uint16_t>(channels_.size() + 1);
  Channel& channel = channels_[id];
  channel = Channel{schema_id, std::string(topic), std::string(message_encoding), metadata};
  channel_message_counts_[id] = 0;
  if (absl::Status status = WriteDataRecord(kChannel, ChannelContent(id, channel)); !status.ok())
    return status;
  return id;
}

absl::Status McapWriter::WriteMessage(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns,
                                      absl::string_view data) {
  if (closed_) return absl::FailedPreconditionError("recording: writer closed");
  auto count = channel_message_counts_.find(channel_id);
  if (count == channel_message_counts_.end()) {
    return absl::InvalidArgumentError(absl::StrCat("channel_id: no channel ", channel_id));
  }
  std::string content;
  PutU16(&content, channel_id);
  PutU32(&content, static_cast<uint32_t>(count->second));  // sequence: per channel, from 0
  PutU64(&content, log_time_ns);
  PutU64(&content, publish_time_ns);
  content.append(data.data(), data.size());
  ++count->second;
  if (message_count_ == 0 || log_time_ns < first_time_) first_time_ = log_time_ns;
  if (message_count_ == 0 || log_time_ns > last_time_) last_time_ = log_time_ns;
  ++message_count_;
  if (options_.chunk_size_bytes > 0) {
    chunk_messages_[channel_id].emplace_back(log_time_ns, chunk_.size());
    if (!chunk_has_messages_ || log_time_ns < chunk_start_time_) chunk_start_time_ = log_time_ns;
    if (!chunk_has_messages_ || log_time_ns > chunk_end_time_) chunk_end_time_ = log_time_ns;
    chunk_has_messages_ = true;
  }
  return WriteDataRecord(kMessage, content);
}

absl::Status McapWriter::Close() {
  if (closed_) return absl::OkStatus();
  closed_ = true;
  const absl::Status flushed = FlushChunk();
  std::string data_end;
  PutU32(&data_end, data_crc_);
  WriteRecord(kDataEnd, data_end, nullptr);

  // Summary: schemas, channels, statistics, each group indexed by a SummaryOffset record.
  const uint64_t summary_start = offset_;
  uint32_t summary_crc = 0;
  struct Group {
    uint8_t opcode;
    uint64_t start;
    uint64_t length;
  };
  std::vector<Group> groups;
  if (!schemas_.empty()) {
    const uint64_t start = offset_;
    for (const auto& [id, schema] : schemas_) WriteRecord(kSchema, SchemaContent(id, schema), &summary_crc);
    groups.push_back({kSchema, start, offset_ - start});
  }
  if (!channels_.empty()) {
    const uint64_t start = offset_;
    for (const auto& [id, channel] : channels_) WriteRecord(kChannel, ChannelContent(id, channel), &summary_crc);
    groups.push_back({kChannel, start, offset_ - start});
  }
  std::string statistics;
  PutU64(&statistics, message_count_);
  PutU16(&statistics, static_cast<uint16_t>(schemas_.size()));
  PutU32(&statistics, static_cast<uint32_t>(channels_.size()));
  PutU32(&statistics, 0);  // attachments
  PutU32(&statistics, 0);  // metadata
  PutU32(&statistics, static_cast<uint32_t>(chunk_indexes_.size()));
  PutU64(&statistics, first_time_);
  PutU64(&statistics, last_time_);
  std::string counts;
  for (const auto& [id, n] : channel_message_counts_) {
    PutU16(&counts, id);
    PutU64(&counts, n);
  }
  PutString(&statistics, counts);
  const uint64_t statistics_start = offset_;
  WriteRecord(kStatistics, statistics, &summary_crc);
  groups.push_back({kStatistics, statistics_start, offset_ - statistics_start});
  if (!chunk_indexes_.empty()) {
    const uint64_t start = offset_;
    for (const ChunkIndex& chunk : chunk_indexes_) {
      std::string record;
      PutU64(&record, chunk.start_time);
      PutU64(&record, chunk.end_time);
      PutU64(&record, chunk.chunk_offset);
      PutU64(&record, chunk.chunk_length);
      std::string offsets;
      for (const auto& [channel, at] : chunk.message_index_offsets) {
        PutU16(&offsets, channel);
        PutU64(&offsets, at);
      }
      PutString(&record, offsets);  // a map is its byte length, then the pairs
      PutU64(&record, chunk.message_index_length);
      PutString(&record, CompressionName());
      PutU64(&record, chunk.compressed_size);
      PutU64(&record, chunk.uncompressed_size);
      WriteRecord(kChunkIndex, record, &summary_crc);
    }
    groups.push_back({kChunkIndex, start, offset_ - start});
  }

  const uint64_t summary_offset_start = offset_;
  for (const Group& group : groups) {
    std::string record;
    record.push_back(static_cast<char>(group.opcode));
    PutU64(&record, group.start);
    PutU64(&record, group.length);
    WriteRecord(kSummaryOffset, record, &summary_crc);
  }
  // The summary CRC also covers the footer's opcode, length and first two fields.
  std::string footer;
  PutU64(&footer, summary_start);
  PutU64(&footer, summary_offset_start);
  std::string footer_prefix;
  footer_prefix.push_back(static_cast<char>(kFooter));
  PutU64(&footer_prefix, footer.size() + 4);
  summary_crc = Crc32(footer, Crc32(footer_prefix, summary_crc));
  PutU32(&footer, summary_crc);
  WriteRecord(kFooter, footer, nullptr);
  const std::string magic(kMagic, sizeof(kMagic));
  out_.write(magic.data(), static_cast<std::streamsize>(magic.size()));
  offset_ += magic.size();
  out_.flush();
  absl::Status status = flushed.ok() ? Check() : flushed;
  out_.close();
  return status;
}

}  // namespace exs2d::orchestrator::recording
