// The MCAP writer: records serialized as the specification's tables give them. Contract
// in io/mcap_writer.hpp.
#include "io/mcap_writer.hpp"

#include <stdexcept>

#include <zlib.h>
#include <zstd.h>

namespace cefc::io {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr std::size_t kMagicSize = 8;

enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kMetadata = 0x0C, kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

// Little-endian serialization of one record's content.
struct Bytes {
  std::string b;
  Bytes& u8(std::uint8_t v) {
    b += static_cast<char>(v);
    return *this;
  }
  Bytes& le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b += static_cast<char>((v >> (8 * i)) & 0xff);
    return *this;
  }
  Bytes& u16(std::uint16_t v) { return le(v, 2); }
  Bytes& u32(std::uint32_t v) { return le(v, 4); }
  Bytes& u64(std::uint64_t v) { return le(v, 8); }
  Bytes& str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    b.append(s);
    return *this;
  }
  Bytes& raw(std::string_view s) {
    b.append(s);
    return *this;
  }
  Bytes& map(const std::map<std::string, std::string>& m) {
    Bytes e;
    for (const auto& [k, v] : m) e.str(k).str(v);
    return str(e.b);
  }
  Bytes& map(const std::map<std::uint16_t, std::uint64_t>& m) {
    Bytes e;
    for (const auto& [k, v] : m) e.u16(k).u64(v);
    return str(e.b);
  }
};

std::string record(Op op, const std::string& content) {
  Bytes r;
  r.u8(op).u64(content.size()).raw(content);
  return r.b;
}

std::uint32_t crc(const std::string& bytes, unsigned long state = 0) {
  return static_cast<std::uint32_t>(
      crc32(state, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

std::string schema_record(std::uint16_t id, const std::string& name, const std::string& enc, const std::string& data) {
  return record(kSchema, Bytes().u16(id).str(name).str(enc).str(data).b);
}

std::string channel_record(std::uint16_t id, std::uint16_t schema, const std::string& topic, const std::string& enc,
                           const std::map<std::string, std::string>& meta) {
  return record(kChannel, Bytes().u16(id).u16(schema).str(topic).str(enc).map(meta).b);
}

}  // namespace

McapWriter::McapWriter(const fs::path& file, Options options) : path_(file), options_(std::move(options)) {
  file_ = std::fopen(file.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot write " + file.string());
  emit(std::string(kMagic, kMagicSize));
  emit(record(kHeader, Bytes().str(options_.profile).str(options_.library).b));
}

McapWriter::~McapWriter() {
  if (file_ != nullptr) {
    try {
      close();
    } catch (...) {  // a destructor does not throw: the file is left incomplete
      if (file_ != nullptr) std::fclose(file_);
    }
  }
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
}

void McapWriter::emit(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw std::runtime_error("cannot write " + path_.string() + " (disk full?)");
  }
  const auto* p = reinterpret_cast<const Bytef*>(bytes.data());
  const auto n = static_cast<uInt>(bytes.size());
  if (section_ == Section::kData) data_crc_ = crc32(data_crc_, p, n);
  if (section_ == Section::kSummary) summary_crc_ = crc32(summary_crc_, p, n);
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  schemas_.push_back({name, encoding, data});
  return static_cast<std::uint16_t>(schemas_.size());
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size()) throw std::invalid_argument("mcap: channel " + topic + ": no schema " + std::to_string(schema_id));
  channels_.push_back({schema_id, topic, message_encoding, metadata});
  sequence_.push_back(0);
  return static_cast<std::uint16_t>(channels_.size() - 1);
}

void McapWriter::write(std::uint16_t channel, std::uint64_t log_time_ns, std::string_view data) {
  if (channel >= channels_.size()) throw std::invalid_argument("mcap: no channel " + std::to_string(channel));
  if (message_count_ > 0 && log_time_ns < last_time_) {
    throw std::invalid_argument("mcap: log time " + std::to_string(log_time_ns) + " ns before " +
                                std::to_string(last_time_) + " ns");
  }
  Channel& c = channels_[channel];
  if (c.schema != 0 && !schemas_[c.schema - 1].in_file) {  // a record before its first use
    const Schema& s = schemas_[c.schema - 1];
    chunk_ += schema_record(c.schema, s.name, s.encoding, s.data);
    schemas_[c.schema - 1].in_file = true;
  }
  if (!c.in_file) {
    chunk_ += channel_record(channel, c.schema, c.topic, c.encoding, c.metadata);
    c.in_file = true;
  }
  if (chunk_index_.empty()) chunk_start_ = log_time_ns;
  chunk_end_ = log_time_ns;
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  Bytes m;
  m.u16(channel).u32(sequence_[channel]++).u64(log_time_ns).u64(log_time_ns).raw(data);
  chunk_ += record(kMessage, m.b);
  if (message_count_ == 0) first_time_ = log_time_ns;
  last_time_ = log_time_ns;
  ++message_count_;
  ++c.count;
  if (chunk_.size() >= options_.chunk_bytes) flush_chunk();
}

std::string McapWriter::chunk_record(std::string_view compressed) {
  const bool zstd = options_.compression == Compression::kZstd;
  Bytes c;
  c.u64(chunk_index_.empty() ? 0 : chunk_start_).u64(chunk_index_.empty() ? 0 : chunk_end_);
  c.u64(chunk_.size()).u32(crc(chunk_)).str(zstd ? "zstd" : "");
  c.u64(compressed.size()).raw(compressed);
  return record(kChunk, c.b);
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  std::string_view packed = chunk_;
  if (options_.compression == Compression::kZstd) {
    if (zstd_ == nullptr) zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) throw std::runtime_error(path_.string() + ": zstd: no compression context");
    const std::size_t bound = ZSTD_compressBound(chunk_.size());
    if (packed_.size() < bound) packed_.resize(bound);  // kept across chunks: no page faults per chunk
    const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), packed_.data(), packed_.size(),
                                            chunk_.data(), chunk_.size(), 1);
    if (ZSTD_isError(n)) throw std::runtime_error(path_.string() + ": zstd: " + ZSTD_getErrorName(n));
    packed = std::string_view(packed_.data(), n);
  }
  ChunkIndex ix{chunk_index_.empty() ? 0 : chunk_start_, chunk_index_.empty() ? 0 : chunk_end_, offset_, 0, 0,
                packed.size(), chunk_.size(), {}};
  const std::string rec = chunk_record(packed);
  ix.length = rec.size();
  emit(rec);
  const std::uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    Bytes e;
    for (const auto& [t, off] : entries) e.u64(t).u64(off);
    ix.index_offsets[channel] = offset_;
    emit(record(kMessageIndex, Bytes().u16(channel).str(e.b).b));
  }
  ix.index_length = offset_ - index_start;
  chunks_.push_back(std::move(ix));
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::add_metadata(const std::string& name, const std::map<std::string, std::string>& values) {
  metadata_.emplace_back(name, values);
}

void McapWriter::write_summary() {
  const std::uint64_t summary_start = offset_;
  std::vector<std::pair<Op, std::pair<std::uint64_t, std::uint64_t>>> groups;  // opcode, (start, length)
  const auto group = [&](Op op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& r : records) emit(r);
    groups.push_back({op, {start, offset_ - start}});
  };
  std::vector<std::string> recs;
  for (std::size_t i = 0; i < schemas_.size(); ++i) {
    recs.push_back(schema_record(static_cast<std::uint16_t>(i + 1), schemas_[i].name, schemas_[i].encoding, schemas_[i].data));
  }
  group(kSchema, recs);
  recs.clear();
  std::map<std::uint16_t, std::uint64_t> counts;
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    const Channel& c = channels_[i];
    recs.push_back(channel_record(static_cast<std::uint16_t>(i), c.schema, c.topic, c.encoding, c.metadata));
    counts[static_cast<std::uint16_t>(i)] = c.count;
  }
  group(kChannel, recs);
  recs.clear();
  for (const auto& c : chunks_) {
    Bytes b;
    b.u64(c.start).u64(c.end).u64(c.offset).u64(c.length).map(c.index_offsets).u64(c.index_length);
    b.str(options_.compression == Compression::kZstd ? "zstd" : "").u64(c.compressed).u64(c.uncompressed);
    recs.push_back(record(kChunkIndex, b.b));
  }
  group(kChunkIndex, recs);
  recs.clear();
  for (const auto& m : metadata_index_) recs.push_back(record(kMetadataIndex, Bytes().u64(m.offset).u64(m.length).str(m.name).b));
  group(kMetadataIndex, recs);
  Bytes st;
  st.u64(message_count_).u16(static_cast<std::uint16_t>(schemas_.size())).u32(static_cast<std::uint32_t>(channels_.size()));
  st.u32(0).u32(static_cast<std::uint32_t>(metadata_.size())).u32(static_cast<std::uint32_t>(chunks_.size()));
  st.u64(first_time_).u64(last_time_).map(counts);
  group(kStatistics, {record(kStatistics, st.b)});
  const std::uint64_t offsets_start = offset_;
  for (const auto& [op, g] : groups) emit(record(kSummaryOffset, Bytes().u8(op).u64(g.first).u64(g.second).b));
  // The CRC runs over every byte from summary_start up to the footer's CRC field.
  const std::string head = Bytes().u8(kFooter).u64(20).u64(summary_start).u64(offsets_start).b;
  emit(head);
  section_ = Section::kEnd;
  emit(Bytes().u32(static_cast<std::uint32_t>(summary_crc_)).b);
  emit(std::string(kMagic, kMagicSize));
}

void McapWriter::close() {
  if (file_ == nullptr) return;
  flush_chunk();
  for (const auto& [name, values] : metadata_) {
    const std::string r = record(kMetadata, Bytes().str(name).map(values).b);
    metadata_index_.push_back({offset_, r.size(), name});
    emit(r);
  }
  const std::string data_end = record(kDataEnd, Bytes().u32(static_cast<std::uint32_t>(data_crc_)).b);
  section_ = Section::kEnd;
  emit(data_end);
  section_ = Section::kSummary;
  write_summary();
  const bool ok = std::fflush(file_) == 0;
  std::fclose(file_);
  file_ = nullptr;
  if (!ok) throw std::runtime_error("cannot write " + path_.string() + " (disk full?)");
}

}  // namespace cefc::io
