#include "frontend/descriptor_hash.h"

#include <algorithm>
#include <opencv2/core/hal/hal.hpp>
#include <random>
#include <stdexcept>

namespace tofslam::frontend {

// The bit positions: a Fisher-Yates draw from mt19937's raw outputs (std::shuffle's algorithm is
// not specified, mt19937's sequence is), distinct within each table.
DescriptorHash::DescriptorHash()
    : buckets_(kTables, std::vector<std::vector<uint32_t>>(size_t{1} << kKeyBits)) {
  std::mt19937 random(20261224u);
  for (int t = 0; t < kTables; ++t) {
    std::vector<int> all(8 * kBytes);
    for (int b = 0; b < 8 * kBytes; ++b) all[b] = b;
    for (int i = 0; i < kKeyBits; ++i) {
      const int j = i + static_cast<int>(random() % static_cast<uint32_t>(8 * kBytes - i));
      std::swap(all[i], all[j]);
      bit_positions_.push_back(all[i]);
    }
  }
}

uint32_t DescriptorHash::Key(const uint8_t* d, int table) const {
  uint32_t key = 0;
  const int* bits = &bit_positions_[static_cast<size_t>(table) * kKeyBits];
  for (int i = 0; i < kKeyBits; ++i)
    key |= static_cast<uint32_t>((d[bits[i] >> 3] >> (bits[i] & 7)) & 1u) << i;
  return key;
}

void DescriptorHash::Add(int64_t owner, const cv::Mat& descriptors) {
  if (descriptors.empty()) return;
  if (descriptors.type() != CV_8U || descriptors.cols != kBytes)
    throw std::invalid_argument("DescriptorHash: descriptors must be CV_8U rows of 32 bytes");
  for (int r = 0; r < descriptors.rows; ++r) {
    const uint8_t* d = descriptors.ptr<uint8_t>(r);
    const uint32_t row = static_cast<uint32_t>(owners_.size());
    descriptors_.insert(descriptors_.end(), d, d + kBytes);
    owners_.push_back(owner);
    for (int t = 0; t < kTables; ++t) buckets_[t][Key(d, t)].push_back(row);
  }
}

std::map<int64_t, int> DescriptorHash::Votes(const cv::Mat& query, int64_t before_owner,
                                             int max_distance) const {
  std::map<int64_t, int> votes;
  if (query.empty() || query.type() != CV_8U || query.cols != kBytes) return votes;
  std::vector<int64_t> near;
  for (int r = 0; r < query.rows; ++r) {
    const uint8_t* q = query.ptr<uint8_t>(r);
    near.clear();
    for (int t = 0; t < kTables; ++t) {
      for (uint32_t row : buckets_[t][Key(q, t)]) {
        if (owners_[row] >= before_owner) continue;
        const uint8_t* d = &descriptors_[static_cast<size_t>(row) * kBytes];
        if (cv::hal::normHamming(q, d, kBytes) <= max_distance) near.push_back(owners_[row]);
      }
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    for (int64_t owner : near) ++votes[owner];
  }
  return votes;
}

size_t DescriptorHash::MemoryBytes() const {
  size_t bytes = descriptors_.capacity() + owners_.capacity() * sizeof(int64_t) +
                 bit_positions_.capacity() * sizeof(int);
  for (const auto& table : buckets_) {
    for (const auto& bucket : table) bytes += sizeof(bucket) + bucket.capacity() * sizeof(uint32_t);
  }
  return bytes;
}

}  // namespace tofslam::frontend
