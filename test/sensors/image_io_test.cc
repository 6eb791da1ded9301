// Image reading: the libjpeg colour path gives the pixels OpenCV gives (baseline, progressive,
// grey), and corrupt or truncated JPEGs raise InputError naming the file.
#include "sensors/io/image_io.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "sensors/input_error.h"
#include "test/temp_dir.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;

// A colour test pattern with edges and noise, so that chroma subsampling and the IDCT matter.
cv::Mat Pattern(int w, int h) {
  cv::Mat bgr(h, w, CV_8UC3);
  std::mt19937 rng(7);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int n = static_cast<int>(rng() % 40);
      bgr.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>((x * 3 + n) % 256), static_cast<uchar>((y * 5) % 256),
                    static_cast<uchar>(((x / 16 + y / 16) % 2) * 200 + n));
    }
  return bgr;
}

std::string WriteBytes(const std::string& name, const std::vector<uchar>& bytes) {
  static const fs::path dir = testing::MakeTempDir("image-io");
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  return path;
}

// ReadColorImage against OpenCV's imdecode (BGR) swapped to RGB, byte for byte.
void ExpectSameAsOpenCv(const std::vector<uchar>& jpeg, const std::string& name) {
  const std::string path = WriteBytes(name, jpeg);
  const ImageRgb8 ours = ReadColorImage(path);
  cv::Mat bgr = cv::imdecode(jpeg, cv::IMREAD_COLOR), rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  ASSERT_EQ(ours.width, rgb.cols);
  ASSERT_EQ(ours.height, rgb.rows);
  ASSERT_TRUE(rgb.isContinuous());
  EXPECT_EQ(0, std::memcmp(ours.data.data(), rgb.data, ours.data.size())) << name;
}

TEST(ImageIo, JpegPixelsEqualOpenCvs) {
  const cv::Mat bgr = Pattern(96, 72);
  std::vector<uchar> baseline, progressive, grey;
  cv::imencode(".jpg", bgr, baseline, {cv::IMWRITE_JPEG_QUALITY, 90});
  cv::imencode(".jpg", bgr, progressive, {cv::IMWRITE_JPEG_PROGRESSIVE, 1});
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  cv::imencode(".jpg", g, grey);
  ExpectSameAsOpenCv(baseline, "baseline.jpg");
  ExpectSameAsOpenCv(progressive, "progressive.jpg");
  ExpectSameAsOpenCv(grey, "grey.jpg");
}

TEST(ImageIo, ExpectedSizeIsChecked) {
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", Pattern(32, 24), jpeg);
  const std::string path = WriteBytes("size.jpg", jpeg);
  EXPECT_NO_THROW(ReadColorImage(path, 32, 24));
  try {
    ReadColorImage(path, 64, 48);
    FAIL() << "no error for the wrong size";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected 64x48"), std::string::npos) << e.what();
  }
}

// Half of the entropy-coded scan cut out (the end-of-image marker kept): libjpeg only warns
// ("premature end of data segment") and fills the rest with grey; here that is an error naming
// the file, not an image with made-up rows.
TEST(ImageIo, CorruptJpegScanIsAnError) {
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", Pattern(64, 48), jpeg);
  size_t sos = 0;
  for (size_t i = 0; i + 1 < jpeg.size(); ++i)
    if (jpeg[i] == 0xFF && jpeg[i + 1] == 0xDA) sos = i;
  ASSERT_GT(sos, 0u);
  const size_t scan = jpeg.size() - 2 - sos;
  jpeg.erase(jpeg.begin() + static_cast<long>(sos + scan / 4),
             jpeg.begin() + static_cast<long>(sos + 3 * scan / 4));
  ASSERT_FALSE(cv::imdecode(jpeg, cv::IMREAD_COLOR).empty()) << "OpenCV decodes it regardless";
  const std::string path = WriteBytes("corrupt.jpg", jpeg);
  try {
    ReadColorImage(path);
    FAIL() << "no error for a corrupt scan";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("JPEG"), std::string::npos) << what;
  }
}

TEST(ImageIo, TruncatedJpegIsAnError) {
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", Pattern(64, 48), jpeg);
  jpeg.resize(jpeg.size() / 2);
  const std::string path = WriteBytes("truncated.jpg", jpeg);
  EXPECT_THROW(ReadColorImage(path), InputError);
}

// A FIFO named as an image (a misconfigured run, a half-set-up camera pipe) fails at once with
// its path instead of waiting for a writer that never comes.
TEST(ImageIo, FifoIsAnErrorNotAHang) {
  const fs::path dir = testing::MakeTempDir("image-io-fifo");
  const std::string path = (dir / "fifo.png").string();
  fs::remove(path);
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  try {
    ReadColorImage(path);
    ADD_FAILURE() << "a FIFO was read as an image";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fifo.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

TEST(ImageIo, PngColourStillReads) {
  std::vector<uchar> png;
  const cv::Mat bgr = Pattern(20, 10);
  cv::imencode(".png", bgr, png);
  const ImageRgb8 img = ReadColorImage(WriteBytes("colour.png", png));
  ASSERT_EQ(img.width, 20);
  const cv::Vec3b p = bgr.at<cv::Vec3b>(3, 5);
  EXPECT_EQ(img.px(5, 3)[0], p[2]);
  EXPECT_EQ(img.px(5, 3)[2], p[0]);
}

// Amplitude images as grey JPEGs or grey PNGs read as OpenCV's IMREAD_UNCHANGED gave them; a
// colour image or a 8-bit depth image is an error naming the file.
TEST(ImageIo, GreyImagesReadAsOpenCvsUnchanged) {
  cv::Mat g;
  cv::cvtColor(Pattern(40, 30), g, cv::COLOR_BGR2GRAY);
  std::vector<uchar> jpeg, png, colour;
  cv::imencode(".jpg", g, jpeg);
  cv::imencode(".png", g, png);
  cv::imencode(".jpg", Pattern(40, 30), colour);
  for (const auto& [name, bytes] : {std::pair{"grey.jpg", jpeg}, std::pair{"grey.png", png}}) {
    const ImageU16 ours = ReadGrayImage(WriteBytes(name, bytes), 40, 30);
    const cv::Mat expected = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(expected.type(), CV_8UC1);
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 40; ++x) ASSERT_EQ(ours.at(x, y), expected.at<uchar>(y, x)) << name;
  }
  const std::string colour_path = WriteBytes("colour_amplitude.jpg", colour);
  EXPECT_THROW(ReadGrayImage(colour_path), InputError);
  try {
    ReadDepthPng(WriteBytes("depth8.png", png));
    ADD_FAILURE() << "an 8-bit depth PNG was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth8.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("16-bit"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tofslam
