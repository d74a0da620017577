#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "support/hal_test_support.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {
namespace {

using test::open_camera;
using test::TempDir;
using test::write_file;

// A deterministic BGR image that differs per seed in every pixel.
cv::Mat pattern_image(int width_px, int height_px, int seed) {
  cv::Mat image(height_px, width_px, CV_8UC3);
  cv::RNG rng(static_cast<std::uint64_t>(seed) + 1);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

CameraOptions images_options(const std::string& dir) {
  return test::file_camera_options("images", dir, 32, 24);
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(ImagesCamera, DeliversFramesInCsvOrderWithTheirTimestampsThenEndOfStream) {
  // GIVEN three images whose CSV order differs from their name order, one in a subfolder
  TempDir dir;
  const cv::Mat a = pattern_image(32, 24, 1);
  const cv::Mat b = pattern_image(32, 24, 2);
  const cv::Mat c = pattern_image(32, 24, 3);
  cv::imwrite(dir.file("b.png"), b);
  cv::imwrite(dir.file("a.png"), a);
  std::filesystem::create_directories(dir.file("sub"));
  cv::imwrite(dir.file("sub/c.png"), c);
  write_file(dir.file("frames.csv"),
             "index,t_us,file\n4,1000,b.png\n7,34333,a.png\n9,67667,sub/c.png\n");
  SimClock clock(5'000);
  auto camera = open_camera(images_options(dir.path()), clock);
  ASSERT_NE(camera, nullptr);

  // WHEN every frame is grabbed
  auto f0 = camera->grab();
  auto f1 = camera->grab();
  auto f2 = camera->grab();
  auto end = camera->grab();
  auto end_again = camera->grab();

  // THEN they come in CSV order, stamped from the CSV, counted from 0, then end of stream
  ASSERT_TRUE(f0 && f1 && f2);
  EXPECT_TRUE(same_pixels(f0->image, b));
  EXPECT_TRUE(same_pixels(f1->image, a));
  EXPECT_TRUE(same_pixels(f2->image, c));
  EXPECT_EQ(f0->t_capture_us, 1000);
  EXPECT_EQ(f1->t_capture_us, 34333);
  EXPECT_EQ(f2->t_capture_us, 67667);
  EXPECT_EQ(f0->sequence, 0U);
  EXPECT_EQ(f1->sequence, 1U);
  EXPECT_EQ(f2->sequence, 2U);
  ASSERT_FALSE(end);
  EXPECT_EQ(end.error().code, ErrorCode::kEndOfStream);
  ASSERT_FALSE(end_again);
  EXPECT_EQ(end_again.error().code, ErrorCode::kEndOfStream);
  EXPECT_EQ(camera->health().valid_count(), 3U);
  EXPECT_EQ(camera->health().failure_count(), 0U);
  EXPECT_EQ(camera->health().status(clock.now_us()), DeviceStatus::kOk);
}

TEST(ImagesCamera, IsDeterministicAcrossInstances) {
  // GIVEN one recording opened twice
  TempDir dir;
  cv::imwrite(dir.file("0.png"), pattern_image(32, 24, 5));
  cv::imwrite(dir.file("1.png"), pattern_image(32, 24, 6));
  write_file(dir.file("frames.csv"), "index,t_us,file\n0,10,0.png\n1,20,1.png\n");
  SimClock clock;
  auto first = open_camera(images_options(dir.path()), clock);
  auto second = open_camera(images_options(dir.path()), clock);
  ASSERT_TRUE(first && second);
  for (int i = 0; i < 2; ++i) {
    // WHEN both are grabbed in step
    auto x = first->grab();
    auto y = second->grab();
    // THEN they deliver identical frames
    ASSERT_TRUE(x && y);
    EXPECT_TRUE(same_pixels(x->image, y->image));
    EXPECT_EQ(x->t_capture_us, y->t_capture_us);
  }
}

TEST(ImagesCamera, MissingImageIsAnErrorNamingItAndTheNextFrameFollows) {
  // GIVEN a CSV whose second row names a file that is not there
  TempDir dir;
  cv::imwrite(dir.file("0.png"), pattern_image(32, 24, 0));
  cv::imwrite(dir.file("2.png"), pattern_image(32, 24, 2));
  write_file(dir.file("frames.csv"), "index,t_us,file\n0,10,0.png\n1,20,gone.png\n2,30,2.png\n");
  SimClock clock;
  auto camera = open_camera(images_options(dir.path()), clock);
  ASSERT_NE(camera, nullptr);

  // WHEN the three rows are grabbed
  auto f0 = camera->grab();
  auto missing = camera->grab();
  auto f2 = camera->grab();

  // THEN the missing one is kNotFound naming the file, is counted as a failure, and the stream
  // goes on with the next frame (sequence counts delivered frames only)
  ASSERT_TRUE(f0);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("gone.png"), std::string::npos);
  ASSERT_TRUE(f2);
  EXPECT_EQ(f2->t_capture_us, 30);
  EXPECT_EQ(f2->sequence, 1U);
  EXPECT_EQ(camera->health().failure_count(), 1U);
}

TEST(ImagesCamera, UndecodableImageIsAnErrorNamingIt) {
  // GIVEN a .png that holds text
  TempDir dir;
  write_file(dir.file("junk.png"), "this is not a PNG");
  write_file(dir.file("frames.csv"), "index,t_us,file\n0,10,junk.png\n");
  SimClock clock;
  auto camera = open_camera(images_options(dir.path()), clock);
  ASSERT_NE(camera, nullptr);
  // WHEN it is grabbed
  auto frame = camera->grab();
  // THEN it is a decode error naming the file
  ASSERT_FALSE(frame);
  EXPECT_EQ(frame.error().code, ErrorCode::kProtocol);
  EXPECT_NE(frame.error().message.find("junk.png"), std::string::npos);
}

TEST(ImagesCamera, ImageOfTheWrongSizeIsRejected) {
  // GIVEN a 16x12 image where 32x24 is configured
  TempDir dir;
  cv::imwrite(dir.file("small.png"), pattern_image(16, 12, 0));
  write_file(dir.file("frames.csv"), "index,t_us,file\n0,10,small.png\n");
  SimClock clock;
  auto camera = open_camera(images_options(dir.path()), clock);
  ASSERT_NE(camera, nullptr);
  // WHEN it is grabbed
  auto frame = camera->grab();
  // THEN the error names the file and both sizes
  ASSERT_FALSE(frame);
  EXPECT_EQ(frame.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(frame.error().message.find("small.png"), std::string::npos);
  EXPECT_NE(frame.error().message.find("16x12"), std::string::npos);
  EXPECT_NE(frame.error().message.find("32x24"), std::string::npos);
}

TEST(ImagesCamera, GreyImageIsDeliveredAsBgr) {
  // GIVEN a single-channel PNG
  TempDir dir;
  cv::Mat grey(24, 32, CV_8UC1, cv::Scalar(77));
  cv::imwrite(dir.file("g.png"), grey);
  write_file(dir.file("frames.csv"), "index,t_us,file\n0,10,g.png\n");
  SimClock clock;
  auto camera = open_camera(images_options(dir.path()), clock);
  ASSERT_NE(camera, nullptr);
  // WHEN it is grabbed
  auto frame = camera->grab();
  // THEN it is 3-channel BGR with the grey value in every channel
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.type(), CV_8UC3);
  EXPECT_EQ(frame->image.at<cv::Vec3b>(5, 5), cv::Vec3b(77, 77, 77));
}

TEST(ImagesCamera, TimestampsOptionPointsAtAnotherCsv) {
  // GIVEN the CSV outside the image directory, with a relative file name
  TempDir dir;
  std::filesystem::create_directories(dir.file("images"));
  cv::imwrite(dir.file("images/0.png"), pattern_image(32, 24, 0));
  write_file(dir.file("times.csv"), "index,t_us,file\n0,123,0.png\n");
  CameraOptions options = images_options(dir.file("images"));
  options.timestamps = dir.file("times.csv");
  SimClock clock;
  auto camera = open_camera(options, clock);
  ASSERT_NE(camera, nullptr);
  // WHEN grabbed
  auto frame = camera->grab();
  // THEN the file resolves against the image directory and the time comes from that CSV
  ASSERT_TRUE(frame) << frame.error().message;
  EXPECT_EQ(frame->t_capture_us, 123);
}

struct BadCsvCase {
  const char* csv;
  const char* expected_in_message;
};

class ImagesCameraBadCsv : public ::testing::TestWithParam<BadCsvCase> {};

TEST_P(ImagesCameraBadCsv, FailsToOpenWithTheLine) {
  // GIVEN a malformed frames.csv
  TempDir dir;
  write_file(dir.file("frames.csv"), GetParam().csv);
  SimClock clock;
  auto camera = make_camera(images_options(dir.path()), clock);
  ASSERT_TRUE(camera);
  // WHEN it is opened
  const Status opened = camera.value()->open(0);
  // THEN opening fails, saying where, and the device is failed
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(opened.error().message.find("frames.csv"), std::string::npos);
  EXPECT_NE(opened.error().message.find(GetParam().expected_in_message), std::string::npos)
      << opened.error().message;
  EXPECT_EQ(camera.value()->health().status(0), DeviceStatus::kFailed);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ImagesCameraBadCsv,
    ::testing::Values(BadCsvCase{"", "empty"}, BadCsvCase{"t_us,file\n0,a.png\n", ":1: "},
                      BadCsvCase{"index,t_us,file\n0,10,a.png\n1,10,b.png\n", ":3: "},
                      BadCsvCase{"index,t_us,file\n1,10,a.png\n0,20,b.png\n", ":3: "},
                      BadCsvCase{"index,t_us,file\n0,ten,a.png\n", ":2: "},
                      BadCsvCase{"index,t_us,file\n0,10\n", ":2: "},
                      BadCsvCase{"index,t_us,file\n0,10,\n", ":2: "},
                      // Found by frames_csv_fuzz: a name ending in '\r' (before the CRLF) that
                      // FrameWriter's row could not give back.
                      BadCsvCase{"index,t_us,file\n0,10,a.png\r\r\n", ":2: file has a control"},
                      BadCsvCase{"index,t_us,file\n0,10,a\tb.png\n", ":2: file has a control"}));

TEST(ImagesCamera, CrLfCsvAndTrailingBlankLineAreAccepted) {
  // GIVEN a CSV written on Windows
  TempDir dir;
  cv::imwrite(dir.file("0.png"), pattern_image(32, 24, 0));
  write_file(dir.file("frames.csv"), "index,t_us,file\r\n0,10,0.png\r\n\r\n");
  SimClock clock;
  auto camera = open_camera(images_options(dir.path()), clock);
  ASSERT_NE(camera, nullptr);
  // WHEN grabbed THEN the file name has no stray '\r'
  auto frame = camera->grab();
  ASSERT_TRUE(frame) << frame.error().message;
  EXPECT_FALSE(camera->grab());
}

TEST(ImagesCamera, MissingDirectoryOrCsvFailsToOpen) {
  // GIVEN a directory that does not exist, and one without frames.csv
  TempDir dir;
  SimClock clock;
  auto nowhere = make_camera(images_options(dir.file("nowhere")), clock);
  auto no_csv = make_camera(images_options(dir.path()), clock);
  ASSERT_TRUE(nowhere && no_csv);
  // WHEN opened
  const Status a = nowhere.value()->open(0);
  const Status b = no_csv.value()->open(0);
  // THEN both fail with kNotFound naming what is missing
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().code, ErrorCode::kNotFound);
  EXPECT_NE(a.error().message.find("nowhere"), std::string::npos);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code, ErrorCode::kNotFound);
  EXPECT_NE(b.error().message.find("frames.csv"), std::string::npos);
}

}  // namespace
}  // namespace vtol
