// DescriptorHash: a descriptor a few bits from a stored one votes for its owner, one far from all
// votes for none; each query row votes once per owner; owners at or after the limit are not
// searched; malformed descriptors are refused.
#include "frontend/descriptor_hash.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

namespace tofslam::frontend {
namespace {

cv::Mat RandomDescriptors(int rows, std::mt19937* random) {
  cv::Mat d(rows, DescriptorHash::kBytes, CV_8U);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < d.cols; ++c) d.at<uint8_t>(r, c) = static_cast<uint8_t>((*random)() & 0xff);
  return d;
}

// `rows` with `bits` random bits flipped each.
cv::Mat Flipped(const cv::Mat& rows, int bits, std::mt19937* random) {
  cv::Mat out = rows.clone();
  for (int r = 0; r < out.rows; ++r) {
    for (int i = 0; i < bits; ++i) {
      const int b = static_cast<int>((*random)() % 256);
      out.at<uint8_t>(r, b / 8) ^= static_cast<uint8_t>(1u << (b % 8));
    }
  }
  return out;
}

TEST(DescriptorHash, NearDescriptorsVoteForTheirOwner) {
  std::mt19937 random(7);
  DescriptorHash hash;
  std::vector<cv::Mat> stored;
  for (int owner = 0; owner < 50; ++owner) {
    stored.push_back(RandomDescriptors(200, &random));
    hash.Add(owner, stored.back());
  }
  EXPECT_EQ(hash.size(), 50u * 200u);
  EXPECT_GT(hash.MemoryBytes(), 50u * 200u * DescriptorHash::kBytes);
  // 100 of owner 17's descriptors, 10 bits off each (ORB matches are typically 10-40 bits off).
  const cv::Mat query = Flipped(stored[17].rowRange(0, 100), 10, &random);
  const std::map<int64_t, int> votes = hash.Votes(query, 1000, 64);
  ASSERT_TRUE(votes.count(17));
  EXPECT_GE(votes.at(17), 90);   // a near neighbour shares a bucket in one of the tables
  EXPECT_LE(votes.at(17), 100);  // once per query row
  for (const auto& [owner, n] : votes) {
    if (owner != 17) ADD_FAILURE() << "random owner " << owner << " got " << n << " votes";
  }
  // Owners from 17 on are not searched.
  EXPECT_EQ(hash.Votes(query, 17, 64).count(17), 0u);
  // Random queries are ~128 bits from everything: no votes within 64 bits.
  EXPECT_TRUE(hash.Votes(RandomDescriptors(100, &random), 1000, 64).empty());
}

TEST(DescriptorHash, MalformedDescriptorsAreRefused) {
  DescriptorHash hash;
  EXPECT_THROW(hash.Add(0, cv::Mat(3, 16, CV_8U, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(hash.Add(0, cv::Mat(3, 32, CV_32F, cv::Scalar(0))), std::invalid_argument);
  hash.Add(0, cv::Mat());  // no descriptors: nothing stored
  EXPECT_EQ(hash.size(), 0u);
  EXPECT_TRUE(hash.Votes(cv::Mat(3, 16, CV_8U, cv::Scalar(0)), 10, 64).empty());
}

}  // namespace
}  // namespace tofslam::frontend
