#include "sensors/io/rosbag/rosbag_record_check.h"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "sensors/input_error.h"

namespace tofslam {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr uint64_t kMaxHeaderBytes = 1u << 20;  // record headers hold a few short fields
constexpr uint8_t kOpConnection = 0x07, kOpChunk = 0x05, kOpIndexData = 0x04, kOpChunkInfo = 0x06,
                  kOpBagHeader = 0x03;

// Reads the record headers and seeks over the data: a few small reads per record.
class RecordWalker {
 public:
  RecordWalker(std::string path, std::FILE* file, uint64_t size)
      : path_(std::move(path)), file_(file), size_(size) {}

  void Walk() {
    const size_t magic = sizeof(kMagic) - 1;
    if (size_ < magic || std::memcmp(Read(0, magic).data(), kMagic, magic) != 0) {
      Fail(0, "not a ROS 1 bag of format 2.0 (it does not start with '#ROSBAG V2.0')");
    }
    WalkRecords(magic, size_, 0);
    // Offsets librosbag seeks to: the index, and each chunk a chunk info record names.
    if (index_pos_ == 0)
      Fail(0, "the bag is not indexed (its recording was not closed): run 'rosbag reindex' on it");
    if (index_pos_ != size_ && !top_starts_.count(index_pos_)) {
      Fail(index_pos_, "the bag header's index_pos is not the start of a record");
    }
    for (const auto& [record, chunk_pos] : chunk_positions_) {
      if (!chunk_starts_.count(chunk_pos)) Fail(record, "a chunk info record names no chunk");
    }
  }

 private:
  using Fields = std::map<std::string, std::string>;

  [[noreturn]] void Fail(uint64_t at, const std::string& what) const {
    if (plain_) {  // inside a compressed chunk: its byte, and where in its uncompressed data
      throw InputError(path_, 0,
                       "byte " + std::to_string(plain_record_) + ": in the compressed chunk, at " +
                           "uncompressed byte " + std::to_string(at - plain_base_) + ": " + what);
    }
    throw InputError(path_, 0, "byte " + std::to_string(at) + ": " + what);
  }

  // Bytes [at, at + n) of the bag, or of the uncompressed chunk being walked.
  std::vector<uint8_t> Read(uint64_t at, uint64_t n) const {
    if (plain_) {
      if (at < plain_base_ || at - plain_base_ + n > plain_->size())
        Fail(at, "cannot read the chunk here");
      const auto begin = plain_->begin() + static_cast<std::ptrdiff_t>(at - plain_base_);
      return std::vector<uint8_t>(begin, begin + static_cast<std::ptrdiff_t>(n));
    }
    std::vector<uint8_t> out(n);
    if (fseeko(file_, static_cast<off_t>(at), SEEK_SET) != 0 ||
        std::fread(out.data(), 1, n, file_) != n) {
      Fail(at, "cannot read the bag here");
    }
    return out;
  }

  uint32_t U32(uint64_t at, uint64_t end, const char* what) const {
    if (at + 4 > end) Fail(at, std::string("the bag ends inside a record (") + what + ")");
    uint32_t v;
    std::memcpy(&v, Read(at, 4).data(), 4);  // little endian, as the format and x86 are
    return v;
  }

  // Records in [begin, end) (a chunk's when chunk_data > 0): each header and data must fit;
  // chunks, index entries and counts are checked against what they point to.
  void WalkRecords(uint64_t begin, uint64_t end, uint64_t chunk_data) {
    const bool top_level = chunk_data == 0;
    for (uint64_t at = begin; at < end;) {
      const uint64_t record = at;
      (top_level ? top_starts_ : chunk_.record_starts).insert(top_level ? at : at - chunk_data);
      const uint32_t header_len = U32(at, end, "header length");
      at += 4;
      if (at + header_len > end || header_len > kMaxHeaderBytes) {
        Fail(record,
             "a record header of " + std::to_string(header_len) + " bytes runs past the end");
      }
      const Fields fields = ParseFields(Read(at, header_len), at);
      at += header_len;
      const uint32_t data_len = U32(at, end, "data length");
      at += 4;
      if (at + data_len > end)
        Fail(record, "record data of " + std::to_string(data_len) + " bytes runs past the end");
      const auto op = fields.find("op");
      if (op == fields.end() || op->second.size() != 1)
        Fail(record, "a record without a one-byte 'op' field");
      const uint8_t code = static_cast<uint8_t>(op->second[0]);
      if (code == kOpChunk && !top_level) Fail(record, "a chunk inside a chunk");
      if (code == kOpChunk) CheckChunk(record, fields, at, data_len);
      if (code == kOpIndexData) CheckIndex(record, fields, at, data_len);
      if (code == kOpChunkInfo) {
        CheckCount(record, fields, data_len, 8, "chunk info");
        chunk_positions_.emplace_back(record, U64Field(record, fields, "chunk_pos"));
      }
      if (code == kOpConnection) CheckConnection(record, fields, at, data_len);
      if (code == kOpBagHeader) index_pos_ = U64Field(record, fields, "index_pos");
      at += data_len;
    }
  }

  // The "name=value" fields of a header read at byte `offset` of the bag.
  Fields ParseFields(const std::vector<uint8_t>& header, uint64_t offset) const {
    Fields fields;
    for (uint64_t at = 0; at < header.size();) {
      if (at + 4 > header.size()) Fail(offset + at, "a header field length runs past its header");
      uint32_t len;
      std::memcpy(&len, header.data() + at, 4);
      at += 4;
      if (at + len > header.size()) Fail(offset + at - 4, "a header field runs past its header");
      const char* f = reinterpret_cast<const char*>(header.data() + at);
      const void* eq = std::memchr(f, '=', len);
      if (!eq) Fail(offset + at - 4, "a header field without '='");
      const size_t name_len = static_cast<size_t>(static_cast<const char*>(eq) - f);
      fields[std::string(f, name_len)] = std::string(f + name_len + 1, len - name_len - 1);
      at += len;
    }
    return fields;
  }

  uint64_t U64Field(uint64_t record, const Fields& fields, const char* name) const {
    const auto it = fields.find(name);
    if (it == fields.end()) Fail(record, std::string("the record has no '") + name + "' field");
    uint64_t v = 0;
    if (it->second.size() != 4 && it->second.size() != 8)
      Fail(record, std::string("field '") + name + "' has a wrong size");
    std::memcpy(&v, it->second.data(), it->second.size());
    return v;
  }

  void CheckChunk(uint64_t record, const Fields& fields, uint64_t data, uint32_t data_len) {
    const uint64_t size = U64Field(record, fields, "size");
    const auto compression = fields.find("compression");
    if (compression == fields.end()) Fail(record, "a chunk without a 'compression' field");
    if (size > kMaxBagChunkBytes)
      Fail(record,
           "a chunk announces " + std::to_string(size) + " bytes uncompressed (more than 512 MiB)");
    chunk_starts_.insert(record);
    chunk_ = Chunk{};
    if (compression->second == "none") {
      if (size != data_len) Fail(record, "an uncompressed chunk's size differs from its data");
      WalkRecords(data, data + data_len, data);
      return;
    }
    // librosbag reads the records of the data it decompresses as trustingly as the file's.
    const std::vector<uint8_t> plain =
        Decompress(record, compression->second, data, data_len, size);
    plain_ = &plain;
    plain_base_ = data;
    plain_record_ = record;
    WalkRecords(data, data + size, data);
    plain_ = nullptr;
  }

  // A chunk's data decompressed; it must come to exactly `size` bytes.
  std::vector<uint8_t> Decompress(uint64_t record, const std::string& compression, uint64_t data,
                                  uint32_t data_len, uint64_t size) const {
    std::vector<uint8_t> in = Read(data, data_len);
    std::vector<uint8_t> out(size + 1);  // + 1: more data than announced shows
    unsigned int out_len = static_cast<unsigned int>(out.size());
    char* src = reinterpret_cast<char*>(in.data());
    char* dst = reinterpret_cast<char*>(out.data());
    bool ok = false;
    if (compression == "lz4") {
      ok = roslz4_buffToBuffDecompress(src, data_len, dst, &out_len) == ROSLZ4_OK;
    } else if (compression == "bz2") {
      ok = BZ2_bzBuffToBuffDecompress(dst, &out_len, src, data_len, 0, 0) == BZ_OK;
    } else {
      Fail(record, "unknown chunk compression '" + compression + "'");
    }
    if (!ok || out_len != size)
      Fail(record, "a " + compression + " chunk that does not decompress to its announced size");
    out.resize(size);
    return out;
  }

  // Version 1 entries (time: 8 bytes, offset into the chunk: 4) of the chunk just walked: each
  // offset must be the start of one of its records.
  void CheckIndex(uint64_t record, const Fields& fields, uint64_t data, uint32_t data_len) const {
    CheckCount(record, fields, data_len, 12, "index");
    if (chunk_starts_.empty()) Fail(record, "an index record before any chunk");
    const std::vector<uint8_t> entries = Read(data, data_len);
    const uint64_t count = U64Field(record, fields, "count");
    for (uint64_t i = 0; i < count; ++i) {
      uint32_t offset;
      std::memcpy(&offset, entries.data() + 12 * i + 8, 4);
      if (!chunk_.record_starts.count(offset))
        Fail(record, "index entry " + std::to_string(i) + " points outside its chunk's records");
    }
  }

  // A connection names its topic, and its data (a header too) the message type, md5sum and
  // definition: librosbag leaks its connection when one is missing.
  void CheckConnection(uint64_t record, const Fields& fields, uint64_t data,
                       uint32_t data_len) const {
    if (!fields.count("conn") || !fields.count("topic"))
      Fail(record, "a connection without 'conn' and 'topic'");
    if (data_len > kMaxHeaderBytes)
      Fail(record, "a connection header of " + std::to_string(data_len) + " bytes");
    const Fields header = ParseFields(Read(data, data_len), data);
    for (const char* name : {"type", "md5sum", "message_definition"}) {
      if (!header.count(name)) Fail(record, std::string("a connection without '") + name + "'");
    }
  }

  void CheckCount(uint64_t record, const Fields& fields, uint32_t data_len, uint64_t entry_bytes,
                  const char* what) const {
    if (U64Field(record, fields, "count") * entry_bytes > data_len) {
      Fail(record, std::string("the ") + what + " record counts more entries than its data holds");
    }
  }

  struct Chunk {
    std::set<uint64_t> record_starts;  // offsets inside the chunk's uncompressed data
  };

  std::string path_;
  std::FILE* file_;
  uint64_t size_;
  std::set<uint64_t> top_starts_, chunk_starts_;
  std::vector<std::pair<uint64_t, uint64_t>> chunk_positions_;  // (chunk info record, chunk_pos)
  uint64_t index_pos_ = 0;
  Chunk chunk_;  // the last chunk walked
  // While a compressed chunk is walked: its uncompressed data, the bag offset its records are
  // numbered from, and the chunk record's own offset.
  const std::vector<uint8_t>* plain_ = nullptr;
  uint64_t plain_base_ = 0, plain_record_ = 0;
};

}  // namespace

void CheckRosbagRecords(const std::string& path) {
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(path, ec);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (ec || !file) throw InputError(path, 0, "cannot open the bag");
  RecordWalker(path, file.get(), size).Walk();
}

}  // namespace tofslam
