// A small MCAP writer (the MCAP file format, major version 0: https://mcap.dev/spec).
//
// The file is chunked and indexed, so a reader opens it from its summary and seeks:
//
//   magic, Header, then per chunk: Chunk (the Schema and Channel records first used in
//   it, then Message records; compressed with zstd or not), one Message Index per
//   channel of the chunk; Metadata records; Data End (CRC-32 of every byte before it,
//   the leading magic included); the summary: every Schema, every Channel, the Chunk
//   Indexes, the Metadata Indexes, one Statistics (message counts per channel); one
//   Summary Offset per group; Footer (summary CRC-32); magic.
//
// Records: an opcode byte, a uint64 content length, the content; integers little-endian,
// strings and maps uint32-length-prefixed. Times are uint64 nanoseconds. CRCs are the
// CRC-32 of zlib. A chunk is closed when its records reach Options::chunk_bytes; zstd
// at level 1.
// Messages must be written in non-decreasing log time (checked: std::invalid_argument).
// Not thread-safe. Errors: std::runtime_error naming the file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cefc::io {

class McapWriter {
 public:
  enum class Compression : std::uint8_t { kNone, kZstd };
  struct Options {
    std::string profile;             ///< "" (no well-known profile)
    std::string library = "cefc";    ///< the Header's library field
    Compression compression = Compression::kZstd;
    std::size_t chunk_bytes = 1u << 20;  ///< uncompressed records per chunk
  };

  /// Creates (truncates) `file` and writes the magic and the Header.
  McapWriter(const std::filesystem::path& file, Options options);
  /// Closes the file if close() was not called; errors then are swallowed.
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema (ids from 1). `encoding` e.g. "jsonschema"; `data` its text.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// A channel (ids from 0) on `schema_id` (0: none) with `message_encoding` e.g. "json".
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// One message; publish time = log time.
  void write(std::uint16_t channel, std::uint64_t log_time_ns, std::string_view data);
  /// A Metadata record (written after the last chunk).
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& values);
  /// Writes what is left: the last chunk, the metadata, Data End, the summary, Footer.
  void close();

  std::uint64_t messages() const { return message_count_; }

 private:
  struct Schema {
    std::string name, encoding, data;
    bool in_file = false;
  };
  struct Channel {
    std::uint16_t schema;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    bool in_file = false;
    std::uint64_t count = 0;
  };
  struct ChunkIndex {
    std::uint64_t start, end, offset, length, index_length, compressed, uncompressed;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  struct MetadataIndex {
    std::uint64_t offset, length;
    std::string name;
  };

  void emit(const std::string& bytes);  ///< to the file, counted, and into the data CRC
  void flush_chunk();
  std::string chunk_record(std::string_view compressed);
  void write_summary();

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  Options options_;
  std::uint64_t offset_ = 0;
  enum class Section : std::uint8_t { kData, kSummary, kEnd };
  Section section_ = Section::kData;
  unsigned long data_crc_ = 0, summary_crc_ = 0;  // zlib's crc32 states
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::string chunk_;  // records of the open chunk
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::vector<ChunkIndex> chunks_;
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> metadata_;
  std::vector<MetadataIndex> metadata_index_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  std::vector<std::uint32_t> sequence_;
  void* zstd_ = nullptr;        // ZSTD_CCtx, reused for every chunk
  std::vector<char> packed_;    // compressed chunk, reused
};

}  // namespace cefc::io
