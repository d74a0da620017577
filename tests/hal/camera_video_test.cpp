#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "support/hal_test_support.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {
namespace {

using test::open_camera;
using test::TempDir;
using test::write_file;

constexpr int kWidthPx = 64;
constexpr int kHeightPx = 48;

// Frame i is a flat colour that survives MJPG compression recognisably.
cv::Scalar frame_colour(int i) {
  return cv::Scalar(20 + 40 * i, 200 - 30 * i, 100);
}

// Writes an MJPG .avi with `frames` frames; returns false if OpenCV cannot write it.
bool write_video(const std::string& path, int frames, int width_px = kWidthPx,
                 int height_px = kHeightPx) {
  cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                         cv::Size(width_px, height_px));
  if (!writer.isOpened()) return false;
  for (int i = 0; i < frames; ++i) {
    writer.write(cv::Mat(height_px, width_px, CV_8UC3, frame_colour(i)));
  }
  return true;
}

std::string csv_for(const std::string& video_name, int rows) {
  std::string csv = "index,t_us,file\n";
  for (int i = 0; i < rows; ++i) {
    csv +=
        std::to_string(i) + "," + std::to_string(1'000'000 + 100'000 * i) + "," + video_name + "\n";
  }
  return csv;
}

CameraOptions video_options(const std::string& path) {
  return test::file_camera_options("video", path, kWidthPx, kHeightPx);
}

TEST(VideoCamera, PairsFrameIWithCsvRowIThenEndOfStream) {
  // GIVEN a 5-frame video and its 5-row frames.csv beside it
  TempDir dir;
  ASSERT_TRUE(write_video(dir.file("flight.avi"), 5));
  write_file(dir.file("frames.csv"), csv_for("flight.avi", 5));
  SimClock clock;
  auto camera = open_camera(video_options(dir.file("flight.avi")), clock);
  ASSERT_NE(camera, nullptr);

  for (int i = 0; i < 5; ++i) {
    // WHEN each frame is grabbed
    auto frame = camera->grab();
    // THEN it is frame i (its colour), stamped with row i, BGR at the configured size
    ASSERT_TRUE(frame) << frame.error().message;
    EXPECT_EQ(frame->t_capture_us, 1'000'000 + 100'000 * i);
    EXPECT_EQ(frame->sequence, static_cast<std::uint64_t>(i));
    EXPECT_EQ(frame->image.type(), CV_8UC3);
    EXPECT_EQ(frame->image.cols, kWidthPx);
    const cv::Scalar mean = cv::mean(frame->image);
    const cv::Scalar expected = frame_colour(i);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], expected[c], 6.0) << "frame " << i;
  }
  // AND then the stream ends cleanly
  auto end = camera->grab();
  ASSERT_FALSE(end);
  EXPECT_EQ(end.error().code, ErrorCode::kEndOfStream);
  EXPECT_EQ(camera->health().failure_count(), 0U);
}

TEST(VideoCamera, DecodesIdenticallyEveryTime) {
  // GIVEN one video opened twice
  TempDir dir;
  ASSERT_TRUE(write_video(dir.file("v.avi"), 3));
  write_file(dir.file("frames.csv"), csv_for("v.avi", 3));
  SimClock clock;
  auto first = open_camera(video_options(dir.file("v.avi")), clock);
  auto second = open_camera(video_options(dir.file("v.avi")), clock);
  ASSERT_TRUE(first && second);
  for (int i = 0; i < 3; ++i) {
    // WHEN both are grabbed THEN the decoded pixels are bit-identical
    auto x = first->grab();
    auto y = second->grab();
    ASSERT_TRUE(x && y);
    EXPECT_EQ(cv::norm(x->image, y->image, cv::NORM_INF), 0.0);
  }
}

TEST(VideoCamera, MoreRowsThanFramesIsAnErrorAtTheEnd) {
  // GIVEN a 3-frame video with a 4-row CSV
  TempDir dir;
  ASSERT_TRUE(write_video(dir.file("v.avi"), 3));
  write_file(dir.file("frames.csv"), csv_for("v.avi", 4));
  SimClock clock;
  auto camera = open_camera(video_options(dir.file("v.avi")), clock);
  ASSERT_NE(camera, nullptr);
  // WHEN grabbed past the video's end
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(camera->grab());
  auto mismatch = camera->grab();
  auto after = camera->grab();
  // THEN the mismatch is reported once, with both counts, then the stream ends
  ASSERT_FALSE(mismatch);
  EXPECT_EQ(mismatch.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(mismatch.error().message.find("after 3 frames"), std::string::npos)
      << mismatch.error().message;
  EXPECT_NE(mismatch.error().message.find("4 rows"), std::string::npos);
  ASSERT_FALSE(after);
  EXPECT_EQ(after.error().code, ErrorCode::kEndOfStream);
}

TEST(VideoCamera, MoreFramesThanRowsIsAnErrorAtTheEnd) {
  // GIVEN a 4-frame video with a 2-row CSV
  TempDir dir;
  ASSERT_TRUE(write_video(dir.file("v.avi"), 4));
  write_file(dir.file("frames.csv"), csv_for("v.avi", 2));
  SimClock clock;
  auto camera = open_camera(video_options(dir.file("v.avi")), clock);
  ASSERT_NE(camera, nullptr);
  // WHEN grabbed past the CSV's end
  ASSERT_TRUE(camera->grab());
  ASSERT_TRUE(camera->grab());
  auto mismatch = camera->grab();
  // THEN it is an error naming the row count, then end of stream
  ASSERT_FALSE(mismatch);
  EXPECT_EQ(mismatch.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(mismatch.error().message.find("more frames"), std::string::npos);
  EXPECT_NE(mismatch.error().message.find("2 rows"), std::string::npos);
  auto after = camera->grab();
  ASSERT_FALSE(after);
  EXPECT_EQ(after.error().code, ErrorCode::kEndOfStream);
}

TEST(VideoCamera, FramesOfTheWrongSizeAreRejected) {
  // GIVEN a 32x24 video where 64x48 is configured
  TempDir dir;
  ASSERT_TRUE(write_video(dir.file("v.avi"), 1, 32, 24));
  write_file(dir.file("frames.csv"), csv_for("v.avi", 1));
  SimClock clock;
  auto camera = open_camera(video_options(dir.file("v.avi")), clock);
  ASSERT_NE(camera, nullptr);
  // WHEN grabbed
  auto frame = camera->grab();
  // THEN the error gives both sizes
  ASSERT_FALSE(frame);
  EXPECT_EQ(frame.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(frame.error().message.find("32x24"), std::string::npos);
  EXPECT_NE(frame.error().message.find("64x48"), std::string::npos);
}

TEST(VideoCamera, CsvOfAnotherVideoFailsToOpen) {
  // GIVEN a frames.csv whose rows name another video
  TempDir dir;
  ASSERT_TRUE(write_video(dir.file("v.avi"), 2));
  write_file(dir.file("frames.csv"), csv_for("other.avi", 2));
  SimClock clock;
  auto camera = make_camera(video_options(dir.file("v.avi")), clock);
  ASSERT_TRUE(camera);
  // WHEN opened
  const Status opened = camera.value()->open(0);
  // THEN it fails naming both files
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message.find("other.avi"), std::string::npos);
  EXPECT_NE(opened.error().message.find("v.avi"), std::string::npos);
}

TEST(VideoCamera, MissingOrUndecodableVideoFailsToOpen) {
  // GIVEN no video, and a "video" that is text
  TempDir dir;
  write_file(dir.file("frames.csv"), csv_for("junk.avi", 1));
  write_file(dir.file("junk.avi"), "not a video at all");
  SimClock clock;
  auto missing = make_camera(video_options(dir.file("missing.avi")), clock);
  auto junk = make_camera(video_options(dir.file("junk.avi")), clock);
  ASSERT_TRUE(missing && junk);
  // WHEN opened
  const Status a = missing.value()->open(0);
  const Status b = junk.value()->open(0);
  // THEN both fail naming the file
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().code, ErrorCode::kNotFound);
  EXPECT_NE(a.error().message.find("missing.avi"), std::string::npos);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("junk.avi"), std::string::npos);
}

}  // namespace
}  // namespace vtol
