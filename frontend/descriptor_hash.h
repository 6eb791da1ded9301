// Approximate nearest neighbours among binary (ORB) descriptors, for the appearance search's
// shortlist (issue 20, item 1): locality-sensitive hashing for Hamming space. Each of kTables
// tables keys a descriptor by kKeyBits of its bits (positions drawn once, with a fixed seed), so
// two descriptors a few bits apart share a bucket in some table with high probability; a query
// compares only against its buckets' descriptors instead of every stored one.
#pragma once

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <vector>

namespace tofslam::frontend {

class DescriptorHash {
 public:
  static constexpr int kBytes = 32;    // ORB's 256-bit descriptors
  static constexpr int kTables = 6;    // more tables: fewer near neighbours missed, more memory
  static constexpr int kKeyBits = 12;  // bits per key: 4096 buckets per table

  DescriptorHash();
  // Keeps the rows of `descriptors` (CV_8U, kBytes columns) as owned by `owner` (ids increase).
  void Add(int64_t owner, const cv::Mat& descriptors);
  // For each owner before `before_owner`: how many rows of `query` have one of its descriptors
  // within max_distance bits in a shared bucket (each query row votes once per owner).
  std::map<int64_t, int> Votes(const cv::Mat& query, int64_t before_owner, int max_distance) const;
  size_t size() const { return owners_.size(); }
  size_t MemoryBytes() const;

 private:
  uint32_t Key(const uint8_t* d, int table) const;

  std::vector<int> bit_positions_;    // kTables * kKeyBits positions in [0, 8 kBytes)
  std::vector<uint8_t> descriptors_;  // kBytes per stored row
  std::vector<int64_t> owners_;       // per stored row
  std::vector<std::vector<std::vector<uint32_t>>> buckets_;  // [table][key] -> stored rows
};

}  // namespace tofslam::frontend
