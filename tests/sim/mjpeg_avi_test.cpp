#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "support/test_support.hpp"
#include "vtolpilot/sim/mjpeg_avi.hpp"

namespace vtol {
namespace {

// A horizontal gradient whose level rises with i: each frame tells itself apart.
cv::Mat gradient_frame(int i) {
  cv::Mat frame(120, 160, CV_8UC3);
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) {
      frame.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(x), static_cast<uchar>(20 * i), static_cast<uchar>(200 - y));
    }
  }
  return frame;
}

TEST(MjpegAvi, AnotherDemuxerReadsEveryFrameAtTheRateWritten) {
  // GIVEN seven distinct frames written at 25 frames a second
  test::TempDir dir;
  const std::string path = dir.file("v.avi");
  MjpegAviWriter writer;
  ASSERT_TRUE(writer.open(path, cv::Size(160, 120), 25.0, 90));
  constexpr int kFrames = 7;
  for (int i = 0; i < kFrames; ++i) ASSERT_TRUE(writer.write(gradient_frame(i)));
  ASSERT_TRUE(writer.close());
  // WHEN FFmpeg's AVI demuxer and MJPEG decoder read it (through OpenCV)
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  ASSERT_TRUE(capture.isOpened());
  // THEN the header's size, rate and frame count are right, and every frame is there, in order,
  // close to what was written (JPEG at quality 90)
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_WIDTH), 160);
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_HEIGHT), 120);
  EXPECT_NEAR(capture.get(cv::CAP_PROP_FPS), 25.0, 1e-6);
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_COUNT), kFrames);
  cv::Mat frame;
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_TRUE(capture.read(frame)) << i;
    cv::Mat diff;
    cv::absdiff(frame, gradient_frame(i), diff);
    const cv::Scalar mean = cv::mean(diff);
    for (int c = 0; c < 3; ++c) EXPECT_LT(mean[c], 3.0) << "frame " << i << " channel " << c;
  }
  EXPECT_FALSE(capture.read(frame));
}

TEST(MjpegAvi, TheRiffSizeIsTheFileLessItsHeader) {
  // GIVEN a closed video of three frames
  test::TempDir dir;
  const std::string path = dir.file("v.avi");
  MjpegAviWriter writer;
  ASSERT_TRUE(writer.open(path, cv::Size(160, 120), 30.0, 80));
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(writer.write(gradient_frame(i)));
  ASSERT_TRUE(writer.close());
  // WHEN its bytes are read
  const std::string bytes = test::read_file(path);
  ASSERT_GT(bytes.size(), 224U);
  auto le32 = [&bytes](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  // THEN it is RIFF AVI with the size of everything after the first 8 bytes, an even movi list,
  // and an idx1 of 16 bytes a frame at the end
  EXPECT_EQ(bytes.substr(0, 4), "RIFF");
  EXPECT_EQ(bytes.substr(8, 4), "AVI ");
  EXPECT_EQ(le32(4), bytes.size() - 8);
  const std::uint32_t movi_size = le32(216);
  EXPECT_EQ(movi_size % 2, 0U);
  const std::size_t idx1 = 220 + movi_size;
  EXPECT_EQ(bytes.substr(idx1, 4), "idx1");
  EXPECT_EQ(le32(idx1 + 4), 3U * 16U);
  EXPECT_EQ(idx1 + 8 + 48, bytes.size());
}

TEST(MjpegAvi, RefusesFramesItCannotStore) {
  // GIVEN an open video of 160×120
  test::TempDir dir;
  MjpegAviWriter writer;
  ASSERT_TRUE(writer.open(dir.file("v.avi"), cv::Size(160, 120), 30.0, 80));
  // WHEN a frame of another size or depth is written THEN it is refused
  EXPECT_FALSE(writer.write(cv::Mat(100, 160, CV_8UC3, cv::Scalar::all(0))));
  EXPECT_FALSE(writer.write(cv::Mat(120, 160, CV_16UC3, cv::Scalar::all(0))));
  EXPECT_TRUE(writer.close());
  // AND nothing can be written once closed
  EXPECT_FALSE(writer.write(gradient_frame(0)));
}

}  // namespace
}  // namespace vtol
