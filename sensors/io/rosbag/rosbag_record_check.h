// A walk over a ROS 1 bag's record structure (format 2.0: "#ROSBAG V2.0", then records of
// header_len, header fields, data_len, data) before librosbag opens it: librosbag allocates
// whatever a length field announces (4 GiB for a damaged header) and trusts counts and offsets,
// so a damaged bag must be refused here with the record's byte offset. Needs no ROS headers.
#pragma once

#include <cstdint>
#include <string>

namespace tofslam {

// Largest uncompressed chunk accepted (rosbag record writes 768 KB chunks; one message larger
// than the chunk size gets a chunk of its own).
inline constexpr uint64_t kMaxBagChunkBytes = 512ull << 20;

// Throws InputError(path, 0, "byte N: what is wrong") for a bag whose records do not fit the file,
// whose header fields are malformed, whose chunk announces more than kMaxBagChunkBytes (or, when
// uncompressed, another size than it has), or whose index counts exceed their data.
void CheckRosbagRecords(const std::string& path);

}  // namespace tofslam
