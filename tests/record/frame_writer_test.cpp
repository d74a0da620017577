#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "support/hal_test_support.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/record/frame_writer.hpp"

namespace vtol {
namespace {

using test::read_file;
using test::TempDir;

constexpr int kWidthPx = 40;
constexpr int kHeightPx = 30;

Frame noise_frame(std::uint64_t sequence, TimeUs t_us) {
  Frame frame;
  frame.image = cv::Mat(kHeightPx, kWidthPx, CV_8UC3);
  cv::RNG rng(sequence + 17);
  rng.fill(frame.image, cv::RNG::UNIFORM, 0, 256);
  frame.sequence = sequence;
  frame.t_capture_us = t_us;
  return frame;
}

// The frames directory replayed as an "images" camera, opened (clocks here start at 0).
std::unique_ptr<Camera> replay(const std::string& frames_dir, const Clock& clock) {
  return test::open_camera(test::file_camera_options("images", frames_dir, kWidthPx, kHeightPx),
                           clock);
}

// Every frame comes back from the frames directory bit-exact, with its time, then the stream ends.
void expect_replays_bit_exact(const std::string& frames_dir, const std::vector<Frame>& frames) {
  SimClock clock;
  auto camera = replay(frames_dir, clock);
  ASSERT_NE(camera, nullptr);
  for (const Frame& original : frames) {
    auto frame = camera->grab();
    ASSERT_TRUE(frame) << frame.error().message;
    EXPECT_EQ(cv::norm(frame->image, original.image, cv::NORM_INF), 0.0);
    EXPECT_EQ(frame->t_capture_us, original.t_capture_us);
  }
  EXPECT_EQ(camera->grab().error().code, ErrorCode::kEndOfStream);
}

TEST(FrameWriter, PngRoundTripThroughTheImagesCameraIsBitExact) {
  // GIVEN four noise frames (worst case for any lossy step) written as PNG
  TempDir dir;
  std::vector<Frame> frames;
  for (std::uint64_t i = 0; i < 4; ++i) frames.push_back(noise_frame(i, 1'000'000 + 33'333 * i));
  {
    auto writer = FrameWriter::open(dir.path(), FrameFormat::kPng, 90);
    ASSERT_TRUE(writer) << writer.error().message;
    for (const Frame& frame : frames) ASSERT_TRUE(writer->write(frame));
    EXPECT_EQ(writer->frames_written(), 4U);
    EXPECT_EQ(writer->frames_dir(), dir.file("frames"));
  }
  // WHEN the frames directory is replayed as an "images" camera
  // THEN every frame comes back bit-exact, with its time, then the stream ends
  expect_replays_bit_exact(dir.file("frames"), frames);
}

TEST(FrameWriter, WritesTheDocumentedLayout) {
  // GIVEN frames 0 and 5 (frames 1..4 were not recorded)
  TempDir dir;
  {
    auto writer = FrameWriter::open(dir.path(), FrameFormat::kPng);
    ASSERT_TRUE(writer);
    ASSERT_TRUE(writer->write(noise_frame(0, 1000)));
    ASSERT_TRUE(writer->write(noise_frame(5, 168'000)));
  }
  // THEN files are named by sequence and the CSV is exactly the documented format
  EXPECT_TRUE(std::filesystem::exists(dir.file("frames/000000.png")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("frames/000005.png")));
  EXPECT_EQ(read_file(dir.file("frames/frames.csv")),
            "index,t_us,file\n0,1000,000000.png\n5,168000,000005.png\n");
}

TEST(FrameWriter, JpegRoundTripIsClose) {
  // GIVEN a smooth gradient frame written as JPEG at quality 95
  TempDir dir;
  Frame frame;
  frame.image = cv::Mat(kHeightPx, kWidthPx, CV_8UC3);
  for (int y = 0; y < kHeightPx; ++y) {
    for (int x = 0; x < kWidthPx; ++x) {
      frame.image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(4 * x), static_cast<uchar>(6 * y), 128);
    }
  }
  frame.t_capture_us = 42;
  {
    auto writer = FrameWriter::open(dir.path(), FrameFormat::kJpeg, 95);
    ASSERT_TRUE(writer);
    ASSERT_TRUE(writer->write(frame));
  }
  EXPECT_TRUE(std::filesystem::exists(dir.file("frames/000000.jpg")));
  // WHEN replayed
  SimClock clock;
  auto camera = replay(dir.file("frames"), clock);
  ASSERT_NE(camera, nullptr);
  auto back = camera->grab();
  // THEN it is close to the original on average
  ASSERT_TRUE(back);
  cv::Mat diff;
  cv::absdiff(back->image, frame.image, diff);
  const cv::Scalar mean = cv::mean(diff);
  for (int c = 0; c < 3; ++c) EXPECT_LT(mean[c], 3.0);
  EXPECT_EQ(back->t_capture_us, 42);
}

TEST(FrameWriter, GreyFrameReplaysAsBgrBitExact) {
  // GIVEN a grey frame written as PNG
  TempDir dir;
  Frame frame;
  frame.image = cv::Mat(kHeightPx, kWidthPx, CV_8UC1);
  cv::RNG(3).fill(frame.image, cv::RNG::UNIFORM, 0, 256);
  {
    auto writer = FrameWriter::open(dir.path(), FrameFormat::kPng);
    ASSERT_TRUE(writer);
    ASSERT_TRUE(writer->write(frame));
  }
  // WHEN replayed
  SimClock clock;
  auto camera = replay(dir.file("frames"), clock);
  ASSERT_NE(camera, nullptr);
  auto back = camera->grab();
  // THEN it is the same grey in all three channels
  ASSERT_TRUE(back);
  cv::Mat expected;
  cv::cvtColor(frame.image, expected, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(cv::norm(back->image, expected, cv::NORM_INF), 0.0);
}

TEST(FrameWriter, CsvReachesTheDiskAtLeastOncePerSecondOfFrameTime) {
  // GIVEN a writer that has written frames at 0, 0.4 and 0.8 s
  TempDir dir;
  auto writer = FrameWriter::open(dir.path(), FrameFormat::kJpeg, 50);
  ASSERT_TRUE(writer);
  ASSERT_TRUE(writer->write(noise_frame(0, 0)));
  ASSERT_TRUE(writer->wait_written());
  const std::string after_first = read_file(dir.file("frames/frames.csv"));
  ASSERT_TRUE(writer->write(noise_frame(1, 400'000)));
  ASSERT_TRUE(writer->write(noise_frame(2, 800'000)));
  ASSERT_TRUE(writer->wait_written());
  const std::string before_a_second = read_file(dir.file("frames/frames.csv"));
  // WHEN the frame at 1.0 s is written (no explicit flush)
  ASSERT_TRUE(writer->write(noise_frame(3, 1'000'000)));
  ASSERT_TRUE(writer->wait_written());
  const std::string after_a_second = read_file(dir.file("frames/frames.csv"));
  // THEN the first row was on disk at once, the next two waited in the buffer, and all rows
  // are there by 1 s of frame time
  EXPECT_EQ(after_first, "index,t_us,file\n0,0,000000.jpg\n");
  EXPECT_EQ(before_a_second, after_first);
  EXPECT_EQ(after_a_second,
            "index,t_us,file\n0,0,000000.jpg\n1,400000,000001.jpg\n2,800000,000002.jpg\n"
            "3,1000000,000003.jpg\n");
}

TEST(FrameWriter, ParallelEncodersKeepTheRowsInOrderAndEachRowAfterItsFile) {
  // GIVEN a writer with four encoders and 40 noise frames, more than its queue holds
  TempDir dir;
  auto writer = FrameWriter::open(dir.path(), FrameFormat::kPng, 90, 4);
  ASSERT_TRUE(writer);
  std::vector<Frame> frames;
  for (std::uint64_t i = 0; i < 40; ++i) frames.push_back(noise_frame(i, 1000 + 33'333 * i));
  // WHEN all are written, each frame's buffer overwritten right after write() (as a camera
  // reusing its buffer would), and the CSV read back at every write
  std::string expected = "index,t_us,file\n";
  for (Frame& frame : frames) {
    const cv::Mat original = frame.image.clone();
    ASSERT_TRUE(writer->write(frame));
    frame.image.setTo(cv::Scalar(0, 0, 0));
    frame.image = original;
    // THEN every row on disk so far names a file that is complete
    const std::string csv = read_file(dir.file("frames/frames.csv"));
    std::istringstream rows(csv);
    std::string row;
    std::getline(rows, row);
    while (std::getline(rows, row)) {
      const std::string name = row.substr(row.rfind(',') + 1);
      EXPECT_FALSE(cv::imread(dir.file("frames/" + name)).empty()) << name;
    }
    expected += std::to_string(frame.sequence) + "," + std::to_string(frame.t_capture_us) + "," +
                cv::format("%06d.png", static_cast<int>(frame.sequence)) + "\n";
  }
  ASSERT_TRUE(writer->wait_written());
  ASSERT_TRUE(writer->flush());
  // AND the rows are in sequence order and every image replays bit-exact
  EXPECT_EQ(read_file(dir.file("frames/frames.csv")), expected);
  expect_replays_bit_exact(dir.file("frames"), frames);
}

TEST(FrameWriter, AFailedWriteIsReportedByTheNextCall) {
  // GIVEN a writer whose frames directory has gone
  TempDir dir;
  auto writer = FrameWriter::open(dir.path(), FrameFormat::kPng);
  ASSERT_TRUE(writer);
  std::filesystem::remove_all(dir.file("frames"));
  // WHEN a frame is written and the encoder has tried
  ASSERT_TRUE(writer->write(noise_frame(0, 1000)));
  const Status waited = writer->wait_written();
  // THEN the failure comes back, and again on the next write
  ASSERT_FALSE(waited);
  EXPECT_NE(waited.error().message.find("000000.png"), std::string::npos);
  EXPECT_FALSE(writer->write(noise_frame(1, 2000)));
}

TEST(FrameWriter, RefusesFramesThatWouldNotReplay) {
  // GIVEN a writer with frame 3 at 1 s written
  TempDir dir;
  auto writer = FrameWriter::open(dir.path(), FrameFormat::kPng);
  ASSERT_TRUE(writer);
  ASSERT_TRUE(writer->write(noise_frame(3, 1'000'000)));
  Frame empty;
  empty.sequence = 10;
  empty.t_capture_us = 2'000'000;
  Frame sixteen_bit = noise_frame(11, 3'000'000);
  sixteen_bit.image = cv::Mat(kHeightPx, kWidthPx, CV_16UC3, cv::Scalar(1000, 1000, 1000));
  // WHEN a repeated sequence, a time going back, an empty and a 16-bit image are written
  const Status same_sequence = writer->write(noise_frame(3, 2'000'000));
  const Status back_in_time = writer->write(noise_frame(4, 1'000'000));
  const Status no_image = writer->write(empty);
  const Status deep = writer->write(sixteen_bit);
  // THEN each is refused and frame 3's file is intact
  EXPECT_FALSE(same_sequence);
  EXPECT_FALSE(back_in_time);
  EXPECT_FALSE(no_image);
  EXPECT_FALSE(deep);
  EXPECT_EQ(writer->frames_written(), 1U);
  ASSERT_TRUE(writer->wait_written());
  ASSERT_TRUE(writer->flush());
  EXPECT_EQ(read_file(dir.file("frames/frames.csv")), "index,t_us,file\n3,1000000,000003.png\n");
}

TEST(FrameWriter, DoesNotOverwriteARecording) {
  // GIVEN a directory that already holds a recording
  TempDir dir;
  {
    auto first = FrameWriter::open(dir.path(), FrameFormat::kPng);
    ASSERT_TRUE(first);
    ASSERT_TRUE(first->write(noise_frame(0, 5)));
  }
  // WHEN a second writer is opened on it
  auto second = FrameWriter::open(dir.path(), FrameFormat::kPng);
  // THEN it is refused and the recording is untouched
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("frames.csv"), std::string::npos);
  EXPECT_EQ(read_file(dir.file("frames/frames.csv")), "index,t_us,file\n0,5,000000.png\n");
}

TEST(FrameWriter, RejectsABadJpegQuality) {
  // GIVEN / WHEN a quality outside 1..100 THEN open fails
  TempDir dir;
  EXPECT_FALSE(FrameWriter::open(dir.path(), FrameFormat::kJpeg, 0));
  EXPECT_FALSE(FrameWriter::open(dir.path(), FrameFormat::kJpeg, 101));
}

}  // namespace
}  // namespace vtol
