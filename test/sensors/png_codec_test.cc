// The libpng codec against OpenCV's imgcodecs (linked by the tests only): the same pixels decoded
// from every layout tofslam reads, the same bytes encoded, and libpng's errors reported.
#include "sensors/io/png_codec.h"

#include <gtest/gtest.h>
#include <png.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace tofslam {
namespace {

cv::Mat RandomImage(int type, uint32_t seed) {
  cv::Mat m(37, 53, type);  // odd sizes: no row padding assumption goes unnoticed
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
  return m;
}

std::vector<uchar> CvPng(const cv::Mat& m) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(".png", m, bytes));
  return bytes;
}

DecodedPng Decode(const std::vector<uchar>& bytes, PngDecode mode) {
  DecodedPng out;
  std::string error;
  EXPECT_TRUE(DecodePng(bytes.data(), bytes.size(), mode, &out, &error)) << error;
  return out;
}

TEST(PngCodec, GreyImagesDecodeAsOpenCvReadsThem) {
  for (const int type : {CV_8UC1, CV_16UC1}) {
    const cv::Mat m = RandomImage(type, 1);
    const DecodedPng d = Decode(CvPng(m), PngDecode::kAsStored);
    ASSERT_EQ(d.channels, 1);
    ASSERT_EQ(d.width, m.cols);
    ASSERT_EQ(d.height, m.rows);
    if (type == CV_16UC1) {
      ASSERT_EQ(d.bit_depth, 16);
      EXPECT_EQ(0, std::memcmp(d.pixels16.data(), m.data, m.total() * 2));
    } else {
      ASSERT_EQ(d.bit_depth, 8);
      EXPECT_EQ(0, std::memcmp(d.pixels8.data(), m.data, m.total()));
    }
  }
}

// Colour, colour with alpha, 16-bit colour and grey all come out as 8-bit RGB, the pixels of
// OpenCV's IMREAD_COLOR (which is BGR).
TEST(PngCodec, AnyLayoutDecodesToRgb8AsOpenCvColour) {
  for (const int type : {CV_8UC3, CV_8UC4, CV_16UC3, CV_8UC1, CV_16UC1}) {
    const std::vector<uchar> bytes = CvPng(RandomImage(type, 2));
    cv::Mat expected = cv::imdecode(bytes, cv::IMREAD_COLOR);
    cv::cvtColor(expected, expected, cv::COLOR_BGR2RGB);
    const DecodedPng d = Decode(bytes, PngDecode::kRgb8);
    ASSERT_EQ(d.channels, 3) << type;
    ASSERT_EQ(d.bit_depth, 8) << type;
    EXPECT_EQ(0, std::memcmp(d.pixels8.data(), expected.data, expected.total() * 3)) << type;
  }
}

// The encoder writes what cv::imencode wrote with its defaults, byte for byte, so runs and maps
// written before and after the switch are the same files.
TEST(PngCodec, EncodesTheBytesOpenCvWrote) {
  const cv::Mat grey8 = RandomImage(CV_8UC1, 3), grey16 = RandomImage(CV_16UC1, 4);
  const cv::Mat rgb = RandomImage(CV_8UC3, 5);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  EXPECT_EQ(EncodePng(grey8.data, grey8.cols, grey8.rows, 1, 8), CvPng(grey8));
  EXPECT_EQ(EncodePng(grey16.data, grey16.cols, grey16.rows, 1, 16), CvPng(grey16));
  EXPECT_EQ(EncodePng(rgb.data, rgb.cols, rgb.rows, 3, 8), CvPng(bgr));
}

// An Adam7-interlaced PNG (written here with libpng itself; OpenCV cannot write one).
std::vector<uchar> InterlacedPng(const cv::Mat& m) {
  std::vector<uchar> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep d, png_size_t n) {
        auto* v = static_cast<std::vector<uchar>*>(png_get_io_ptr(p));
        v->insert(v->end(), d, d + n);
      },
      nullptr);
  const int depth = m.depth() == CV_16U ? 16 : 8;
  png_set_IHDR(png, info, m.cols, m.rows, depth,
               m.channels() == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_ADAM7,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (depth == 16) png_set_swap(png);
  std::vector<png_bytep> rows(m.rows);
  for (int y = 0; y < m.rows; ++y) rows[y] = const_cast<png_bytep>(m.ptr<uchar>(y));
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

TEST(PngCodec, InterlacedImagesDecodeAsOpenCvReadsThem) {
  for (const int type : {CV_8UC1, CV_16UC1, CV_8UC3}) {
    const std::vector<uchar> bytes = InterlacedPng(RandomImage(type, 8));
    const cv::Mat expected = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);  // BGR for colour
    const DecodedPng d = Decode(bytes, type == CV_8UC3 ? PngDecode::kRgb8 : PngDecode::kAsStored);
    ASSERT_EQ(d.width, expected.cols);
    ASSERT_EQ(d.height, expected.rows);
    if (type == CV_16UC1) {
      EXPECT_EQ(0, std::memcmp(d.pixels16.data(), expected.data, expected.total() * 2));
    } else if (type == CV_8UC1) {
      EXPECT_EQ(0, std::memcmp(d.pixels8.data(), expected.data, expected.total()));
    } else {
      cv::Mat rgb;
      cv::cvtColor(expected, rgb, cv::COLOR_BGR2RGB);
      EXPECT_EQ(0, std::memcmp(d.pixels8.data(), rgb.data, rgb.total() * 3));
    }
  }
}

TEST(PngCodec, RoundTripsSixteenBitValues) {
  std::vector<uint16_t> px(64 * 48);
  std::mt19937 rng(6);
  for (uint16_t& v : px) v = static_cast<uint16_t>(rng());
  px[0] = 0;
  px[1] = 65535;
  const DecodedPng d = Decode(EncodePng(px.data(), 64, 48, 1, 16), PngDecode::kAsStored);
  EXPECT_EQ(d.pixels16, px);
}

TEST(PngCodec, CorruptAndTruncatedDataAreErrorsWithLibpngsMessage) {
  std::vector<uchar> bytes = CvPng(RandomImage(CV_16UC1, 7));
  std::vector<uchar> truncated(bytes.begin(), bytes.begin() + bytes.size() / 2);
  DecodedPng out;
  std::string error;
  EXPECT_FALSE(DecodePng(truncated.data(), truncated.size(), PngDecode::kAsStored, &out, &error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  bytes[bytes.size() / 2] ^= 0xFF;  // inside the image data: a CRC or inflate error
  error.clear();
  EXPECT_FALSE(DecodePng(bytes.data(), bytes.size(), PngDecode::kAsStored, &out, &error));
  EXPECT_FALSE(error.empty());
  const uchar not_png[16] = {'n', 'o', 't', ' ', 'a', ' ', 'p', 'n', 'g'};
  EXPECT_FALSE(DecodePng(not_png, sizeof(not_png), PngDecode::kAsStored, &out, &error));
  EXPECT_THROW(EncodePng(not_png, 2, 2, 2, 8), std::invalid_argument);
}

}  // namespace
}  // namespace tofslam
