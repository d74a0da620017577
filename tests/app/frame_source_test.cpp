// FrameSource: the frames of a directory or a video, with their names, indices and times.
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "support/test_support.hpp"
#include "vtolpilot/app/frame_source.hpp"

namespace vtol {
namespace {

using test::TempDir;
using test::write_file;

// A small flat 16x12 image of the given grey level, written with cv::imwrite.
void write_image(const std::string& path, int level, int channels = 3) {
  ASSERT_TRUE(cv::imwrite(path, cv::Mat(12, 16, CV_8UC(channels), cv::Scalar::all(level)))) << path;
}

struct Read {
  std::string file;
  std::size_t index = 0;  // index() after the frame
  TimeUs t_us = 0;
  cv::Size size;
  int channels = 0;
};

// Every frame of source, until the end or the first error (returned in error).
std::vector<Read> read_all(FrameSource& source, std::optional<Error>* error = nullptr) {
  std::vector<Read> reads;
  cv::Mat bgr;
  Read r;
  for (;;) {
    Expected<bool> more = source.next(bgr, r.file, r.t_us);
    if (!more) {
      if (error) *error = more.error();
      break;
    }
    if (!*more) break;
    r.index = source.index();
    r.size = bgr.size();
    r.channels = bgr.channels();
    reads.push_back(r);
  }
  return reads;
}

TEST(FrameSource, ReadsTheImagesOfADirectoryInNameOrderSkippingOtherFiles) {
  // GIVEN images of every accepted kind, written out of name order, and files that are not images
  TempDir dir;
  write_image(dir.file("d.pgm"), 40, 1);  // grey
  write_image(dir.file("a.png"), 10);
  write_image(dir.file("c.jpg"), 30);
  write_image(dir.file("b.BMP"), 20);
  write_image(dir.file("e.ppm"), 50);
  write_image(dir.file("f.tiff"), 60);
  write_file(dir.file("notes.txt"), "not an image\n");
  std::filesystem::create_directories(dir.file("sub.png"));  // a directory, not a file

  // WHEN the directory is opened at 10 Hz and read to the end
  Expected<FrameSource> source = FrameSource::open(dir.path(), 10.0);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_FALSE(source->is_video());
  const std::vector<Read> reads = read_all(*source);

  // THEN the images come in name order, all as 3-channel BGR, counted from 1 by index()
  const std::vector<std::string> names = {"a.png", "b.BMP", "c.jpg", "d.pgm", "e.ppm", "f.tiff"};
  ASSERT_EQ(reads.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(reads[i].file, names[i]);
    EXPECT_EQ(reads[i].index, i + 1);
    EXPECT_EQ(reads[i].size, cv::Size(16, 12));
    EXPECT_EQ(reads[i].channels, 3);
    // AND without frames.csv they are timed at the given rate from 0
    EXPECT_EQ(reads[i].t_us, static_cast<TimeUs>(i) * 100'000);
  }
  // AND the end stays the end
  cv::Mat bgr;
  std::string file;
  TimeUs t_us = 0;
  Expected<bool> again = source->next(bgr, file, t_us);
  ASSERT_TRUE(again);
  EXPECT_FALSE(*again);
}

TEST(FrameSource, TakesFrameTimesFromFramesCsvAndTheRateForImagesItDoesNotName) {
  // GIVEN three images and a frames.csv that times two of them
  TempDir dir;
  write_image(dir.file("0.png"), 10);
  write_image(dir.file("1.png"), 20);
  write_image(dir.file("2.png"), 30);
  write_file(dir.file("frames.csv"), "index,t_us,file\n0,5000,0.png\n2,71000,2.png\n");

  // WHEN the directory is opened at 20 Hz and read
  Expected<FrameSource> source = FrameSource::open(dir.path(), 20.0);
  ASSERT_TRUE(source) << source.error().message;
  const std::vector<Read> reads = read_all(*source);

  // THEN the named images carry their recorded times, the other its index at 20 Hz
  ASSERT_EQ(reads.size(), 3u);
  EXPECT_EQ(reads[0].t_us, 5'000);
  EXPECT_EQ(reads[1].t_us, 50'000);
  EXPECT_EQ(reads[2].t_us, 71'000);
}

TEST(FrameSource, AMalformedFramesCsvIsAnError) {
  // GIVEN an image and a frames.csv without its header
  TempDir dir;
  write_image(dir.file("0.png"), 10);
  write_file(dir.file("frames.csv"), "0,5000,0.png\n");
  // WHEN the directory is opened
  Expected<FrameSource> source = FrameSource::open(dir.path(), 10.0);
  // THEN it fails, naming the file
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().message.find("frames.csv"), std::string::npos) << source.error().message;
}

TEST(FrameSource, ReadsTheOptionalAttitudeAndHeightColumns) {
  // GIVEN frames.csv with roll, pitch, yaw and height columns, one row leaving them empty
  TempDir dir;
  write_image(dir.file("0.png"), 10);
  write_image(dir.file("1.png"), 20);
  write_file(dir.file("frames.csv"),
             "index,t_us,file,roll,pitch,yaw,height\n0,1000,0.png,0.1,-0.05,1.5,3.25\n"
             "1,2000,1.png,,,,\n");
  // WHEN the directory is read
  Expected<FrameSource> source = FrameSource::open(dir.path(), 10.0);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_TRUE(source->has_attitude_columns());
  EXPECT_TRUE(source->has_height_column());
  cv::Mat bgr;
  std::string file;
  TimeUs t_us = 0;
  ASSERT_TRUE(source->next(bgr, file, t_us).value());
  // THEN each frame carries its row's values, and the empty fields are unknown
  EXPECT_EQ(t_us, 1000);
  ASSERT_TRUE(source->attitude().has_tilt());
  EXPECT_DOUBLE_EQ(*source->attitude().roll_rad, 0.1);
  EXPECT_DOUBLE_EQ(*source->attitude().pitch_rad, -0.05);
  EXPECT_DOUBLE_EQ(*source->attitude().yaw_rad, 1.5);
  EXPECT_DOUBLE_EQ(*source->attitude().height_m, 3.25);
  ASSERT_TRUE(source->next(bgr, file, t_us).value());
  EXPECT_FALSE(source->attitude().has_tilt());
  EXPECT_FALSE(source->attitude().height_m.has_value());
}

TEST(FrameSource, BadOptionalColumnsAreErrorsNamingTheLine) {
  // GIVEN frames.csv files with an unknown column, a repeated one, a non-number and degrees
  const char* const kBad[][2] = {
      {"index,t_us,file,altitude\n0,1,0.png,3\n", ":1: unknown column 'altitude'"},
      {"index,t_us,file,roll,roll\n0,1,0.png,0,0\n", "given twice"},
      {"index,t_us,file,height\n0,1,0.png,high\n", ":2: height is not a number"},
      {"index,t_us,file,roll\n0,1,0.png,30\n", "radians"},
      {"index,t_us,file,height\n0,1,0.png\n", ":2: expected 4 fields"},
  };
  for (const auto& bad : kBad) {
    TempDir dir;
    write_image(dir.file("0.png"), 10);
    write_file(dir.file("frames.csv"), bad[0]);
    // WHEN the directory is opened
    Expected<FrameSource> source = FrameSource::open(dir.path(), 10.0);
    // THEN it fails with the reason
    ASSERT_FALSE(source) << bad[0];
    EXPECT_NE(source.error().message.find(bad[1]), std::string::npos) << source.error().message;
  }
}

TEST(FrameSource, AMissingInputIsNotFound) {
  // GIVEN a path that does not exist
  TempDir dir;
  // WHEN it is opened
  Expected<FrameSource> source = FrameSource::open(dir.file("nothing"), 10.0);
  // THEN it fails with kNotFound, naming the path
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().code, ErrorCode::kNotFound);
  EXPECT_NE(source.error().message.find("nothing: no such file or directory"), std::string::npos)
      << source.error().message;
}

TEST(FrameSource, ADirectoryWithoutImagesIsNotFound) {
  // GIVEN an empty directory, and one holding only a frames.csv and a text file
  TempDir empty;
  TempDir no_images;
  write_file(no_images.file("frames.csv"), "index,t_us,file\n0,5000,0.png\n");
  write_file(no_images.file("readme.txt"), "x\n");
  for (const std::string& path : {empty.path(), no_images.path()}) {
    // WHEN it is opened
    Expected<FrameSource> source = FrameSource::open(path, 10.0);
    // THEN it fails with kNotFound "no images in DIR"
    ASSERT_FALSE(source) << path;
    EXPECT_EQ(source.error().code, ErrorCode::kNotFound);
    EXPECT_EQ(source.error().message, "no images in " + path);
  }
}

TEST(FrameSource, AnImageThatDoesNotDecodeIsAnErrorAfterTheFramesBeforeIt) {
  // GIVEN a good image followed in name order by a .png that holds no image
  TempDir dir;
  write_image(dir.file("a.png"), 10);
  write_file(dir.file("b.png"), "this is not a PNG\n");
  Expected<FrameSource> source = FrameSource::open(dir.path(), 10.0);
  ASSERT_TRUE(source) << source.error().message;

  // WHEN it is read
  std::optional<Error> error;
  const std::vector<Read> reads = read_all(*source, &error);

  // THEN the good frame comes, then kIo naming the bad file
  ASSERT_EQ(reads.size(), 1u);
  EXPECT_EQ(reads[0].file, "a.png");
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->code, ErrorCode::kIo);
  EXPECT_NE(error->message.find("cannot read image"), std::string::npos) << error->message;
  EXPECT_NE(error->message.find("b.png"), std::string::npos) << error->message;
}

TEST(FrameSource, AVideoGivesItsNameForEveryFrameAndIsTimedAtItsOwnRate) {
  // GIVEN a 3-frame 25 fps video
  TempDir dir;
  const std::string path = dir.file("flight.avi");
  {
    cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0,
                           cv::Size(32, 24));
    if (!writer.isOpened()) GTEST_SKIP() << "OpenCV cannot write an MJPG video here";
    for (int i = 0; i < 3; ++i) writer.write(cv::Mat(24, 32, CV_8UC3, cv::Scalar(40 * i, 80, 120)));
  }

  // WHEN it is opened with a configured rate of 10 Hz and read
  Expected<FrameSource> source = FrameSource::open(path, 10.0);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_TRUE(source->is_video());
  const std::vector<Read> reads = read_all(*source);

  // THEN every frame is named after the video and timed at 25 fps
  ASSERT_EQ(reads.size(), 3u);
  for (std::size_t i = 0; i < reads.size(); ++i) {
    EXPECT_EQ(reads[i].file, "flight.avi");
    EXPECT_EQ(reads[i].index, i + 1);
    EXPECT_EQ(reads[i].size, cv::Size(32, 24));
    EXPECT_EQ(reads[i].t_us, static_cast<TimeUs>(i) * 40'000);
  }
}

TEST(FrameSource, AFileThatIsNotAVideoIsAnIoError) {
  // GIVEN a regular file that no decoder reads
  TempDir dir;
  write_file(dir.file("junk.avi"), "not a video\n");
  // WHEN it is opened
  Expected<FrameSource> source = FrameSource::open(dir.file("junk.avi"), 10.0);
  // THEN it fails with kIo "cannot decode video"
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().code, ErrorCode::kIo);
  EXPECT_NE(source.error().message.find("cannot decode video"), std::string::npos);
}

}  // namespace
}  // namespace vtol
