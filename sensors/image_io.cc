#include "sensors/image_io.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "sensors/atomic_file.h"
#include "sensors/input_error.h"

namespace tofslam {

namespace {

std::vector<unsigned char> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "image file is missing or unreadable");
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in),
                                    std::istreambuf_iterator<char>());
}

bool IsPng(const std::vector<unsigned char>& b) {
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size() >= 8 && std::memcmp(b.data(), kSig, 8) == 0;
}
bool IsJpeg(const std::vector<unsigned char>& b) {
  return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
}

// Decodes with OpenCV after checking that the file is complete (libpng and libjpeg accept some
// truncated files and return garbage rows).
cv::Mat Decode(const std::string& path, int flags) {
  const std::vector<unsigned char> bytes = ReadBytes(path);
  if (bytes.empty()) throw InputError(path, 0, "image file is empty");
  if (IsPng(bytes)) {
    // A complete PNG ends with the IEND chunk: 4-byte length 0, "IEND", 4-byte CRC.
    if (bytes.size() < 20 || std::memcmp(&bytes[bytes.size() - 8], "IEND", 4) != 0) {
      throw InputError(path, 0, "truncated PNG (no IEND chunk at the end)");
    }
  } else if (IsJpeg(bytes)) {
    size_t end = bytes.size();
    while (end > 2 && (bytes[end - 1] == 0 || bytes[end - 1] == '\n')) --end;  // padding
    if (end < 4 || bytes[end - 2] != 0xFF || bytes[end - 1] != 0xD9) {
      throw InputError(path, 0, "truncated JPEG (no end-of-image marker)");
    }
  } else {
    throw InputError(path, 0, "not a PNG or JPEG file");
  }
  cv::Mat img;
  try {
    img = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, std::string("corrupt image: ") + e.what());
  }
  if (img.empty()) throw InputError(path, 0, "corrupt image (the decoder rejected it)");
  return img;
}

void CheckSize(const std::string& path, const cv::Mat& img, int w, int h) {
  if ((w > 0 && img.cols != w) || (h > 0 && img.rows != h)) {
    throw InputError(path, 0,
                     "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                         ", expected " + std::to_string(w) + "x" + std::to_string(h));
  }
}

ImageU16 ToU16(const cv::Mat& img) {
  ImageU16 out(img.cols, img.rows);
  cv::Mat wrap(img.rows, img.cols, CV_16UC1, out.data.data());
  if (img.depth() == CV_16U) {
    img.copyTo(wrap);
  } else {
    img.convertTo(wrap, CV_16U);
  }
  return out;
}

}  // namespace

ImageU16 ReadDepthPng(const std::string& path, int expected_width, int expected_height) {
  const cv::Mat img = Decode(path, cv::IMREAD_UNCHANGED | cv::IMREAD_ANYDEPTH);
  if (img.channels() != 1 || img.depth() != CV_16U) {
    throw InputError(path, 0,
                     "depth image must be 16-bit single-channel, found " +
                         std::to_string(img.elemSize1() * 8) + "-bit with " +
                         std::to_string(img.channels()) + " channel(s)");
  }
  CheckSize(path, img, expected_width, expected_height);
  return ToU16(img);
}

ImageU16 ReadGrayImage(const std::string& path, int expected_width, int expected_height) {
  const cv::Mat img = Decode(path, cv::IMREAD_UNCHANGED | cv::IMREAD_ANYDEPTH);
  if (img.channels() != 1 || (img.depth() != CV_16U && img.depth() != CV_8U)) {
    throw InputError(path, 0, "amplitude image must be 8- or 16-bit single-channel");
  }
  CheckSize(path, img, expected_width, expected_height);
  return ToU16(img);
}

ImageRgb8 ReadColorImage(const std::string& path, int expected_width, int expected_height) {
  const cv::Mat img = Decode(path, cv::IMREAD_COLOR);
  CheckSize(path, img, expected_width, expected_height);
  ImageRgb8 out(img.cols, img.rows);
  cv::Mat wrap(img.rows, img.cols, CV_8UC3, out.data.data());
  cv::cvtColor(img, wrap, cv::COLOR_BGR2RGB);
  return out;
}

void WritePng16(const std::string& path, const ImageU16& image) {
  const cv::Mat wrap(image.height, image.width, CV_16UC1,
                     const_cast<uint16_t*>(image.data.data()));
  WriteAtomicWith(path, [&](const std::string& tmp) { return cv::imwrite(tmp, wrap); });
}

void WriteGray8Png(const std::string& path, const ImageU16& image) {
  const cv::Mat wrap(image.height, image.width, CV_16UC1,
                     const_cast<uint16_t*>(image.data.data()));
  cv::Mat gray;
  wrap.convertTo(gray, CV_8U);  // saturates at 255
  WriteAtomicWith(path, [&](const std::string& tmp) { return cv::imwrite(tmp, gray); });
}

void WriteColorImage(const std::string& path, const ImageRgb8& image) {
  const cv::Mat wrap(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(wrap, bgr, cv::COLOR_RGB2BGR);
  WriteAtomicWith(path, [&](const std::string& tmp) { return cv::imwrite(tmp, bgr); });
}

}  // namespace tofslam
