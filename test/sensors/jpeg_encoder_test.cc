// The libjpeg encoder against OpenCV's imgcodecs (linked by the tests only): the bytes
// cv::imencode wrote at the same quality, from RGB and from BGR rows.
#include "sensors/io/jpeg_encoder.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sensors/input_error.h"
#include "sensors/io/jpeg_decoder.h"

namespace tofslam {
namespace {

cv::Mat Gradient() {
  cv::Mat bgr(48, 64, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(4 * x, 5 * y, 3 * x + y);
  }
  return bgr;
}

TEST(JpegEncoder, EncodesTheBytesOpenCvWrote) {
  const cv::Mat bgr = Gradient();
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  for (const int quality : {95, 70}) {
    std::vector<uchar> expected;
    ASSERT_TRUE(cv::imencode(".jpg", bgr, expected, {cv::IMWRITE_JPEG_QUALITY, quality}));
    EXPECT_EQ(EncodeJpeg(rgb.data, rgb.cols, rgb.rows, JpegPixels::kRgb, quality), expected);
    EXPECT_EQ(EncodeJpeg(bgr.data, bgr.cols, bgr.rows, JpegPixels::kBgr, quality), expected);
  }
}

TEST(JpegEncoder, DecodesBackNearTheInputAndRejectsBadArguments) {
  const cv::Mat bgr = Gradient();
  const std::vector<unsigned char> jpeg =
      EncodeJpeg(bgr.data, bgr.cols, bgr.rows, JpegPixels::kBgr, 95);
  const ImageRgb8 back = DecodeJpegRgb("gradient.jpg", jpeg.data(), jpeg.size());
  ASSERT_EQ(back.width, 64);
  ASSERT_EQ(back.height, 48);
  const cv::Vec3b in = bgr.at<cv::Vec3b>(20, 30);
  EXPECT_NEAR(back.px(30, 20)[0], in[2], 8);
  EXPECT_NEAR(back.px(30, 20)[2], in[0], 8);
  EXPECT_THROW(EncodeJpeg(bgr.data, 0, 48, JpegPixels::kRgb, 95), std::invalid_argument);
  EXPECT_THROW(EncodeJpeg(bgr.data, 64, 48, JpegPixels::kRgb, 101), std::invalid_argument);
  // A colour JPEG is not a grey image.
  EXPECT_THROW(DecodeJpegGray("colour.jpg", jpeg.data(), jpeg.size()), InputError);
}

}  // namespace
}  // namespace tofslam
