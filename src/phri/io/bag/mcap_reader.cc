#include "phri/io/bag/mcap_reader.h"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "phri/io/bag/decompress.h"

namespace phri {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr uint64_t kMagicSize = 8;
constexpr uint64_t kRecordHeader = 9;  // opcode + uint64 length
constexpr uint64_t kFooterRecord = kRecordHeader + 20;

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
  kDataEnd = 0x0F,
};

const char* OpcodeName(uint8_t opcode) {
  switch (opcode) {
    case 0x01:
      return "Header";
    case 0x02:
      return "Footer";
    case 0x03:
      return "Schema";
    case 0x04:
      return "Channel";
    case 0x05:
      return "Message";
    case 0x06:
      return "Chunk";
    case 0x07:
      return "Message Index";
    case 0x08:
      return "Chunk Index";
    case 0x09:
      return "Attachment";
    case 0x0A:
      return "Attachment Index";
    case 0x0B:
      return "Statistics";
    case 0x0C:
      return "Metadata";
    case 0x0D:
      return "Metadata Index";
    case 0x0E:
      return "Summary Offset";
    case 0x0F:
      return "Data End";
    default:
      return "unknown";
  }
}

uint32_t Crc32(uint32_t crc, std::string_view bytes) {
  // zlib's crc32 is the CRC-32 (ISO-HDLC) that MCAP specifies.
  while (!bytes.empty()) {
    const auto n = static_cast<uInt>(std::min<size_t>(bytes.size(), 1u << 30));
    crc = static_cast<uint32_t>(::crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), n));
    bytes.remove_prefix(n);
  }
  return crc;
}

std::string Hex(uint32_t value) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "0x%08x", value);
  return buffer;
}

std::string HexByte(uint8_t value) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "0x%02x", value);
  return buffer;
}

}  // namespace

std::string McapMessage::Where() const {
  if (chunk_offset) {
    return "Message record at offset " + std::to_string(offset) +
           " of the records in the Chunk at offset " + std::to_string(*chunk_offset);
  }
  return "Message record at offset " + std::to_string(offset);
}

std::string McapReader::At(uint8_t opcode, uint64_t offset) const {
  return source_->name() + ": " + OpcodeName(opcode) + " record (opcode " + HexByte(opcode) +
         ") at offset " + std::to_string(offset);
}

McapReader::McapReader(std::unique_ptr<ByteSource> source) : source_(std::move(source)) {
  const std::string& file = source_->name();
  const uint64_t size = source_->size();
  std::string bytes;
  if (size < kMagicSize) {
    throw std::runtime_error(file + ": " + std::to_string(size) +
                             " bytes, too short for an MCAP file (truncated?)");
  }
  source_->Read(0, kMagicSize, &bytes, "leading magic");
  if (bytes != std::string_view(kMagic, kMagicSize)) {
    throw std::runtime_error(file + ": not an MCAP file (no MCAP magic at offset 0)");
  }
  // Header record.
  source_->Read(kMagicSize, kRecordHeader, &bytes, "Header record");
  Cursor head(bytes, kMagicSize, file + ": record at offset 8");
  const uint8_t opcode = head.U8("opcode");
  if (opcode != kHeader) {
    throw std::runtime_error(file + ": the first record (offset 8) has opcode " + Hex(opcode) +
                             ", expected the Header record (0x01)");
  }
  const uint64_t header_length = head.U64("record length");
  if (header_length > size - kMagicSize - kRecordHeader) {
    throw std::runtime_error(At(kHeader, kMagicSize) + " claims " + std::to_string(header_length) +
                             " bytes, the file has " + std::to_string(size) + " (truncated?)");
  }
  source_->Read(kMagicSize + kRecordHeader, header_length, &bytes, "Header record");
  Cursor header(bytes, kMagicSize + kRecordHeader, At(kHeader, kMagicSize));
  profile_ = std::string(header.String("profile"));
  header.String("library");
  data_start_ = kMagicSize + kRecordHeader + header_length;

  // Footer and trailing magic.
  if (size < data_start_ + kFooterRecord + kMagicSize) {
    throw std::runtime_error(file +
                             ": no room for the Footer record and the closing magic after "
                             "the Header (the file ends at " +
                             std::to_string(size) +
                             "; truncated? a recording that did not close its bag)");
  }
  source_->Read(size - kMagicSize, kMagicSize, &bytes, "closing magic");
  if (bytes != std::string_view(kMagic, kMagicSize)) {
    throw std::runtime_error(file + ": no MCAP magic at the end of the file (offset " +
                             std::to_string(size - kMagicSize) +
                             "): truncated, or a recording that did not close its bag");
  }
  const uint64_t footer_offset = size - kMagicSize - kFooterRecord;
  std::string footer_bytes;
  source_->Read(footer_offset, kFooterRecord, &footer_bytes, "Footer record");
  Cursor footer(footer_bytes, footer_offset, At(kFooter, footer_offset));
  if (const uint8_t op = footer.U8("opcode"); op != kFooter) {
    footer.Fail("opcode " + HexByte(op) + ", expected the Footer record (0x02)");
  }
  if (const uint64_t length = footer.U64("record length"); length != 20) {
    footer.Fail("length " + std::to_string(length) + ", expected 20");
  }
  const uint64_t summary_start = footer.U64("summary_start");
  footer.U64("summary_offset_start");
  const uint32_t summary_crc = footer.U32("summary_crc");
  data_end_ = footer_offset;
  if (summary_start == 0) return;
  if (summary_start < data_start_ || summary_start > footer_offset) {
    footer.Fail("summary_start " + std::to_string(summary_start) +
                " is outside the file's "
                "records [" +
                std::to_string(data_start_) + ", " + std::to_string(footer_offset) + "]");
  }
  if (footer_offset - summary_start > BagLimits::kMaxChunkBytes) {
    footer.Fail("the summary section would be " + std::to_string(footer_offset - summary_start) +
                " bytes, more than the limit of " + std::to_string(BagLimits::kMaxChunkBytes));
  }
  std::string summary;
  source_->Read(summary_start, footer_offset - summary_start, &summary, "summary section");
  if (summary_crc != 0) {
    // CRC of the summary section and the footer up to (not including) summary_crc.
    const uint32_t crc = Crc32(Crc32(0, summary), std::string_view(footer_bytes).substr(0, 25));
    if (crc != summary_crc) {
      throw std::runtime_error(file + ": the summary section (offset " +
                               std::to_string(summary_start) + ") has CRC " + Hex(crc) +
                               ", the Footer says " + Hex(summary_crc) + " (corrupt file)");
    }
  }
  has_summary_ = true;
  data_end_ = summary_start;
  ParseRecords(summary, summary_start, std::nullopt, nullptr, nullptr, nullptr, true);
}

void McapReader::AddSchema(McapSchema schema, const std::string& where) {
  if (schema.id == 0) throw std::runtime_error(where + ": schema id 0 is reserved");
  const auto [it, inserted] = schemas_.emplace(schema.id, schema);
  if (!inserted && (it->second.name != schema.name || it->second.data != schema.data ||
                    it->second.encoding != schema.encoding)) {
    throw std::runtime_error(where + ": schema " + std::to_string(schema.id) + " ('" + schema.name +
                             "') redefined differently (it was '" + it->second.name + "')");
  }
}

void McapReader::AddChannel(McapChannel channel, const std::string& where) {
  const auto [it, inserted] = channels_.emplace(channel.id, channel);
  if (!inserted &&
      (it->second.topic != channel.topic || it->second.schema_id != channel.schema_id ||
       it->second.message_encoding != channel.message_encoding)) {
    throw std::runtime_error(where + ": channel " + std::to_string(channel.id) + " ('" +
                             channel.topic + "') redefined differently (it was '" +
                             it->second.topic + "')");
  }
}

void McapReader::ParseRecords(std::string_view data, uint64_t base,
                              std::optional<uint64_t> chunk_offset,
                              const std::function<bool(const McapChannel&)>* want,
                              const Visitor* visit, std::map<uint16_t, uint64_t>* counts,
                              bool summary) {
  const std::string context = chunk_offset ? source_->name() + ": records of the Chunk at offset " +
                                                 std::to_string(*chunk_offset)
                                           : source_->name();
  uint64_t pos = 0;
  while (pos < data.size()) {
    const uint64_t at = base + pos;
    auto where = [&](uint8_t op) {
      return chunk_offset
                 ? context + ": " + OpcodeName(op) + " record at offset " + std::to_string(pos)
                 : At(op, at);
    };
    if (data.size() - pos < kRecordHeader) {
      throw std::runtime_error(context + ": " + std::to_string(data.size() - pos) +
                               " stray bytes at offset " + std::to_string(at) +
                               ", too few for a record (truncated?)");
    }
    Cursor framing(data.substr(pos, kRecordHeader), at, where(0));
    const uint8_t opcode = framing.U8("opcode");
    const uint64_t length = framing.U64("record length");
    if (length > data.size() - pos - kRecordHeader) {
      throw std::runtime_error(where(opcode) + " claims " + std::to_string(length) +
                               " bytes, only " + std::to_string(data.size() - pos - kRecordHeader) +
                               " remain (truncated or corrupt)");
    }
    const std::string_view content = data.substr(pos + kRecordHeader, length);
    const uint64_t content_at = at + kRecordHeader;
    pos += kRecordHeader + length;
    if (chunk_offset && opcode != kSchema && opcode != kChannel && opcode != kMessage) {
      throw std::runtime_error(where(opcode) +
                               ": a Chunk holds only Schema, Channel and "
                               "Message records");
    }
    switch (opcode) {
      case kSchema: {
        Cursor c(content, content_at, where(opcode));
        McapSchema schema;
        schema.id = c.U16("id");
        schema.name = std::string(c.String("name"));
        schema.encoding = std::string(c.String("encoding"));
        schema.data = std::string(c.String("data"));
        AddSchema(std::move(schema), where(opcode));
        break;
      }
      case kChannel: {
        Cursor c(content, content_at, where(opcode));
        McapChannel channel;
        channel.id = c.U16("id");
        channel.schema_id = c.U16("schema_id");
        channel.topic = std::string(c.String("topic"));
        channel.message_encoding = std::string(c.String("message_encoding"));
        Cursor metadata = c.Sub32("metadata");
        while (!metadata.AtEnd()) {
          metadata.String("metadata key");
          metadata.String("metadata value");
        }
        if (channel.schema_id != 0 && !schemas_.count(channel.schema_id) && !summary) {
          c.Fail("channel '" + channel.topic + "' refers to schema " +
                 std::to_string(channel.schema_id) + ", which no Schema record before it defines");
        }
        AddChannel(std::move(channel), where(opcode));
        break;
      }
      case kMessage: {
        if (summary) throw std::runtime_error(where(opcode) + ": a Message in the summary section");
        Cursor c(content, content_at, where(opcode));
        McapMessage message;
        message.channel_id = c.U16("channel_id");
        message.sequence = c.U32("sequence");
        message.log_time = c.U64("log_time");
        message.publish_time = c.U64("publish_time");
        message.data = c.Rest();
        message.offset = chunk_offset ? pos - kRecordHeader - length : at;
        message.chunk_offset = chunk_offset;
        const auto channel = channels_.find(message.channel_id);
        if (channel == channels_.end()) {
          c.Fail("refers to channel " + std::to_string(message.channel_id) +
                 ", which no Channel record before it defines");
        }
        if (counts != nullptr) ++(*counts)[message.channel_id];
        if (visit != nullptr && (*want)(channel->second)) (*visit)(channel->second, message);
        break;
      }
      case kChunk:
        if (summary) throw std::runtime_error(where(opcode) + ": a Chunk in the summary section");
        ReadChunk(content, at, want, visit, counts);
        break;
      case kChunkIndex: {
        Cursor c(content, content_at, where(opcode));
        c.U64("message_start_time");
        c.U64("message_end_time");
        ChunkIndex index;
        index.chunk_start_offset = c.U64("chunk_start_offset");
        index.chunk_length = c.U64("chunk_length");
        Cursor offsets = c.Sub32("message_index_offsets");
        while (!offsets.AtEnd()) {
          index.channels.push_back(offsets.U16("channel id"));
          offsets.U64("message index offset");
        }
        if (summary) chunk_indexes_.push_back(std::move(index));
        break;
      }
      case kStatistics: {
        if (!summary) break;
        Cursor c(content, content_at, where(opcode));
        McapStatistics statistics;
        statistics.message_count = c.U64("message_count");
        c.U16("schema_count");
        c.U32("channel_count");
        c.U32("attachment_count");
        c.U32("metadata_count");
        c.U32("chunk_count");
        statistics.message_start_time = c.U64("message_start_time");
        statistics.message_end_time = c.U64("message_end_time");
        Cursor counts_map = c.Sub32("channel_message_counts");
        while (!counts_map.AtEnd()) {
          const uint16_t id = counts_map.U16("channel id");
          statistics.channel_message_counts[id] = counts_map.U64("message count");
        }
        statistics_ = std::move(statistics);
        break;
      }
      case kDataEnd:
        // Data End closes the data section; ScanData handles it, so here it is misplaced.
        throw std::runtime_error(where(opcode) + ": unexpected here");
      case kHeader:
      case kFooter:
        throw std::runtime_error(where(opcode) + ": unexpected here");
      default:
        break;  // Message Index, Attachment, Metadata, indexes, unknown: not needed, skipped.
    }
  }
}

void McapReader::ReadChunk(std::string_view content, uint64_t offset,
                           const std::function<bool(const McapChannel&)>* want,
                           const Visitor* visit, std::map<uint16_t, uint64_t>* counts) {
  const std::string where = At(kChunk, offset);
  Cursor c(content, offset + kRecordHeader, where);
  c.U64("message_start_time");
  c.U64("message_end_time");
  const uint64_t uncompressed_size = c.U64("uncompressed_size");
  const uint32_t uncompressed_crc = c.U32("uncompressed_crc");
  const std::string compression(c.String("compression"));
  const std::string_view records = c.Bytes64("records");
  if (uncompressed_size > BagLimits::kMaxChunkBytes) {
    c.Fail("uncompressed_size " + std::to_string(uncompressed_size) + " is over the limit of " +
           std::to_string(BagLimits::kMaxChunkBytes) + " bytes");
  }
  std::string inflated;
  std::string_view plain;
  if (compression.empty()) {
    if (records.size() != uncompressed_size) {
      c.Fail("uncompressed chunk of " + std::to_string(records.size()) +
             " bytes, uncompressed_size says " + std::to_string(uncompressed_size));
    }
    plain = records;
  } else if (compression == "zstd") {
    inflated = ZstdDecompress(records, uncompressed_size, BagLimits::kMaxChunkBytes, where);
    plain = inflated;
  } else if (compression == "lz4") {
    inflated = Lz4FrameDecompress(records, uncompressed_size, where);
    plain = inflated;
  } else {
    c.Fail("compression '" + compression +
           "' is not one MCAP defines (expected '', 'zstd' or "
           "'lz4')");
  }
  if (uncompressed_crc != 0) {
    const uint32_t crc = Crc32(0, plain);
    if (crc != uncompressed_crc) {
      c.Fail("the decompressed records have CRC " + Hex(crc) + ", the chunk says " +
             Hex(uncompressed_crc) + " (corrupt file)");
    }
  }
  ParseRecords(plain, 0, offset, want, visit, counts, false);
}

void McapReader::ScanData(const std::function<bool(const McapChannel&)>* want, const Visitor* visit,
                          std::map<uint16_t, uint64_t>* counts) {
  // Record by record, so that no more than one record is in memory at a time. The CRC of the
  // data section (everything before the Data End record) is accumulated on the way.
  std::string record;
  source_->Read(0, data_start_, &record, "Header record");
  uint32_t crc = Crc32(0, record);
  uint64_t pos = data_start_;
  while (pos < data_end_) {
    if (data_end_ - pos < kRecordHeader) {
      throw std::runtime_error(source_->name() + ": " + std::to_string(data_end_ - pos) +
                               " stray bytes at offset " + std::to_string(pos) +
                               ", too few for a record (truncated or corrupt)");
    }
    source_->Read(pos, kRecordHeader, &record, "record header");
    Cursor framing(record, pos, source_->name() + ": record at offset " + std::to_string(pos));
    const uint8_t opcode = framing.U8("opcode");
    const uint64_t length = framing.U64("record length");
    if (length > data_end_ - pos - kRecordHeader) {
      throw std::runtime_error(At(opcode, pos) + " claims " + std::to_string(length) +
                               " bytes, only " + std::to_string(data_end_ - pos - kRecordHeader) +
                               " remain before " + (has_summary_ ? "the summary" : "the footer") +
                               " (truncated or corrupt)");
    }
    if (opcode == kDataEnd) {
      source_->Read(pos + kRecordHeader, length, &record, "Data End record");
      Cursor c(record, pos + kRecordHeader, At(opcode, pos));
      const uint32_t expected = c.U32("data_section_crc");
      if (expected != 0 && crc != expected) {
        c.Fail("the data section has CRC " + Hex(crc) + ", the record says " + Hex(expected) +
               " (corrupt file)");
      }
      return;
    }
    const bool needed = opcode == kSchema || opcode == kChannel || opcode == kMessage ||
                        opcode == kChunk || opcode == kHeader || opcode == kFooter;
    const uint64_t limit =
        opcode == kMessage ? BagLimits::kMaxMessageBytes + 22 : BagLimits::kMaxChunkBytes + 64;
    if (needed && length > limit) {
      throw std::runtime_error(At(opcode, pos) + " is " + std::to_string(length) +
                               " bytes, over the limit of " + std::to_string(limit));
    }
    if (needed) {
      source_->Read(pos, kRecordHeader + length, &record, OpcodeName(opcode));
      crc = Crc32(crc, record);
      ParseRecords(record, pos, std::nullopt, want, visit, counts, false);
    } else {
      // Not needed (attachments, metadata, message indexes): read in blocks for the CRC only.
      crc = Crc32(crc, record);
      constexpr uint64_t kBlock = uint64_t{1} << 20;
      for (uint64_t done = 0; done < length; done += kBlock) {
        source_->Read(pos + kRecordHeader + done, std::min(kBlock, length - done), &record,
                      OpcodeName(opcode));
        crc = Crc32(crc, record);
      }
    }
    pos += kRecordHeader + length;
  }
}

const std::map<uint16_t, McapSchema>& McapReader::schemas() {
  if (!has_summary_ && !scanned_) {
    ScanData(nullptr, nullptr, nullptr);
    scanned_ = true;
  }
  return schemas_;
}

const std::map<uint16_t, McapChannel>& McapReader::channels() {
  schemas();
  return channels_;
}

const McapSchema* McapReader::SchemaOf(const McapChannel& channel) const {
  const auto it = schemas_.find(channel.schema_id);
  return it == schemas_.end() ? nullptr : &it->second;
}

void McapReader::ReadMessages(const std::function<bool(const McapChannel&)>& want,
                              const Visitor& visit) {
  std::map<uint16_t, uint64_t> counts;
  if (!has_summary_ || chunk_indexes_.empty()) {
    ScanData(&want, &visit, &counts);
    scanned_ = true;
  } else {
    std::vector<ChunkIndex> chunks = chunk_indexes_;
    std::sort(chunks.begin(), chunks.end(), [](const ChunkIndex& a, const ChunkIndex& b) {
      return a.chunk_start_offset < b.chunk_start_offset;
    });
    std::string record;
    for (const ChunkIndex& chunk : chunks) {
      const bool wanted =
          chunk.channels.empty() ||
          std::any_of(chunk.channels.begin(), chunk.channels.end(), [&](uint16_t id) {
            const auto it = channels_.find(id);
            return it == channels_.end() || want(it->second);
          });
      if (!wanted) continue;
      const std::string where = source_->name() + ": the Chunk Index entry for offset " +
                                std::to_string(chunk.chunk_start_offset);
      if (chunk.chunk_start_offset < data_start_ || chunk.chunk_start_offset > data_end_ ||
          chunk.chunk_length > data_end_ - chunk.chunk_start_offset ||
          chunk.chunk_length < kRecordHeader) {
        throw std::runtime_error(where + " (length " + std::to_string(chunk.chunk_length) +
                                 ") points outside the data section [" +
                                 std::to_string(data_start_) + ", " + std::to_string(data_end_) +
                                 ")");
      }
      if (chunk.chunk_length > BagLimits::kMaxChunkBytes + 64) {
        throw std::runtime_error(where + ": a chunk of " + std::to_string(chunk.chunk_length) +
                                 " bytes, over the limit");
      }
      source_->Read(chunk.chunk_start_offset, chunk.chunk_length, &record, "Chunk record");
      Cursor framing(record, chunk.chunk_start_offset, where);
      const uint8_t opcode = framing.U8("opcode");
      const uint64_t length = framing.U64("record length");
      if (opcode != kChunk || length != chunk.chunk_length - kRecordHeader) {
        throw std::runtime_error(where + ": the record there has opcode " + Hex(opcode) +
                                 " and length " + std::to_string(length) +
                                 ", expected a Chunk (0x06) of " +
                                 std::to_string(chunk.chunk_length - kRecordHeader));
      }
      ReadChunk(std::string_view(record).substr(kRecordHeader), chunk.chunk_start_offset, &want,
                &visit, &counts);
    }
  }
  // The summary's counts are a promise about the whole file: check them for what was read.
  if (statistics_ && !statistics_->channel_message_counts.empty()) {
    for (const auto& [id, channel] : channels_) {
      if (!want(channel)) continue;
      const auto it = statistics_->channel_message_counts.find(id);
      const uint64_t promised = it == statistics_->channel_message_counts.end() ? 0 : it->second;
      const uint64_t found = counts.count(id) ? counts.at(id) : 0;
      if (promised != found) {
        throw std::runtime_error(source_->name() + ": the Statistics record says channel " +
                                 std::to_string(id) + " ('" + channel.topic + "') has " +
                                 std::to_string(promised) + " messages, the file holds " +
                                 std::to_string(found) + " (truncated or corrupt)");
      }
    }
  }
}

}  // namespace phri
