#include "vtolpilot/sim/mjpeg_avi.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>

namespace vtol {

namespace {

constexpr std::uint32_t kAvifHasIndex = 0x10;
constexpr std::uint32_t kAviifKeyframe = 0x10;
constexpr std::uint64_t kMaxRiffBytes = 1ULL << 30;
// Byte offsets of the header fields known only at close (the header layout is fixed: below).
constexpr std::streamoff kRiffSizeAt = 4, kAvihMaxBytesPerSecAt = 36, kAvihFramesAt = 48,
                         kAvihBufferAt = 60, kStrhLengthAt = 140, kStrhBufferAt = 144,
                         kMoviSizeAt = 216, kMoviFourccAt = 220;

void put32(std::vector<char>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put16(std::vector<char>& b, std::uint16_t v) {
  b.push_back(static_cast<char>(v & 0xFF));
  b.push_back(static_cast<char>(v >> 8));
}
void fourcc(std::vector<char>& b, const char* code) {
  b.insert(b.end(), code, code + 4);
}

}  // namespace

Status MjpegAviWriter::open(const std::string& path, cv::Size size, double fps, int jpeg_quality) {
  if (file_.is_open()) (void)close();
  file_.open(path, std::ios::binary | std::ios::trunc);
  if (!file_) return make_error(ErrorCode::kIo, "cannot write video " + path);
  path_ = path;
  size_ = size;
  fps_ = fps;
  quality_ = jpeg_quality;
  index_.clear();
  largest_frame_ = 0;
  const auto w = static_cast<std::uint32_t>(size.width);
  const auto h = static_cast<std::uint32_t>(size.height);
  std::vector<char> b;
  fourcc(b, "RIFF");
  put32(b, 0);  // at close
  fourcc(b, "AVI ");
  fourcc(b, "LIST");
  put32(b, 192);  // 'hdrl' + avih chunk (8 + 56) + strl list (8 + 116)
  fourcc(b, "hdrl");
  fourcc(b, "avih");
  put32(b, 56);
  put32(b, static_cast<std::uint32_t>(std::lround(1e6 / fps)));  // µs per frame
  put32(b, 0);                                                   // max bytes/s: at close
  put32(b, 0);                                                   // padding granularity
  put32(b, kAvifHasIndex);
  put32(b, 0);  // frames: at close
  put32(b, 0);  // initial frames
  put32(b, 1);  // streams
  put32(b, 0);  // suggested buffer: at close
  put32(b, w);
  put32(b, h);
  for (int i = 0; i < 4; ++i) put32(b, 0);
  fourcc(b, "LIST");
  put32(b, 116);  // 'strl' + strh (8 + 56) + strf (8 + 40)
  fourcc(b, "strl");
  fourcc(b, "strh");
  put32(b, 56);
  fourcc(b, "vids");
  fourcc(b, "MJPG");
  put32(b, 0);  // flags
  put16(b, 0);  // priority
  put16(b, 0);  // language
  put32(b, 0);  // initial frames
  put32(b, 1000);
  put32(b, static_cast<std::uint32_t>(std::lround(fps * 1000.0)));  // rate / scale = fps
  put32(b, 0);                                                      // start
  put32(b, 0);                                                      // length: at close
  put32(b, 0);                                                      // suggested buffer: at close
  put32(b, 0xFFFFFFFFu);                                            // quality: default
  put32(b, 0);                                                      // sample size: varies
  put16(b, 0);
  put16(b, 0);
  put16(b, static_cast<std::uint16_t>(w));
  put16(b, static_cast<std::uint16_t>(h));
  fourcc(b, "strf");
  put32(b, 40);  // BITMAPINFOHEADER
  put32(b, 40);
  put32(b, w);
  put32(b, h);
  put16(b, 1);   // planes
  put16(b, 24);  // bits per pixel
  fourcc(b, "MJPG");
  put32(b, w * h * 3);
  for (int i = 0; i < 4; ++i) put32(b, 0);
  fourcc(b, "LIST");
  put32(b, 0);  // movi size: at close
  fourcc(b, "movi");
  file_.write(b.data(), static_cast<std::streamsize>(b.size()));
  if (!file_) return make_error(ErrorCode::kIo, "cannot write video " + path);
  return {};
}

Status MjpegAviWriter::write(const cv::Mat& bgr) {
  if (!file_.is_open()) return make_error(ErrorCode::kInvalidArgument, "video is not open");
  if (bgr.size() != size_ || bgr.type() != CV_8UC3) {
    return make_error(ErrorCode::kInvalidArgument,
                      "video " + path_ + ": frame is not 8-bit BGR of the opened size");
  }
  if (!cv::imencode(".jpg", bgr, jpeg_, {cv::IMWRITE_JPEG_QUALITY, quality_}))
    return make_error(ErrorCode::kIo, "video " + path_ + ": JPEG encoding failed");
  const auto at = static_cast<std::uint64_t>(file_.tellp());
  const std::uint64_t padded = jpeg_.size() + (jpeg_.size() & 1);
  // Room for this chunk and the index (16 bytes a frame) below the limit.
  if (at + 8 + padded + 16 * (index_.size() + 1) + 8 > kMaxRiffBytes)
    return make_error(ErrorCode::kIo, "video " + path_ + ": 1 GiB reached, frame dropped");
  const auto size = static_cast<std::uint32_t>(jpeg_.size());
  std::vector<char> header;
  fourcc(header, "00dc");
  put32(header, size);
  file_.write(header.data(), 8);
  file_.write(reinterpret_cast<const char*>(jpeg_.data()), size);
  if (size & 1) file_.put('\0');  // chunks are word-aligned
  if (!file_) return make_error(ErrorCode::kIo, "cannot write video " + path_);
  index_.push_back({static_cast<std::uint32_t>(at - kMoviFourccAt), size});
  largest_frame_ = std::max(largest_frame_, size);
  return {};
}

Status MjpegAviWriter::close() {
  if (!file_.is_open()) return {};
  const auto movi_end = static_cast<std::uint64_t>(file_.tellp());
  std::vector<char> idx;
  fourcc(idx, "idx1");
  put32(idx, static_cast<std::uint32_t>(16 * index_.size()));
  for (const IndexEntry& e : index_) {
    fourcc(idx, "00dc");
    put32(idx, kAviifKeyframe);
    put32(idx, e.offset);
    put32(idx, e.size);
  }
  file_.write(idx.data(), static_cast<std::streamsize>(idx.size()));
  const auto end = static_cast<std::uint64_t>(file_.tellp());
  const auto frames = static_cast<std::uint32_t>(index_.size());
  const auto buffer = largest_frame_ + 8;
  const auto bytes_per_s =
      static_cast<std::uint32_t>(std::min<double>(0xFFFFFFFFu, std::ceil(buffer * fps_)));
  auto patch = [this](std::streamoff at, std::uint64_t value) {
    std::vector<char> b;
    put32(b, static_cast<std::uint32_t>(value));
    file_.seekp(at);
    file_.write(b.data(), 4);
  };
  patch(kRiffSizeAt, end - 8);
  patch(kAvihMaxBytesPerSecAt, bytes_per_s);
  patch(kAvihFramesAt, frames);
  patch(kAvihBufferAt, buffer);
  patch(kStrhLengthAt, frames);
  patch(kStrhBufferAt, buffer);
  patch(kMoviSizeAt, movi_end - (kMoviSizeAt + 4));
  file_.close();
  if (!file_) return make_error(ErrorCode::kIo, "cannot write video " + path_);
  return {};
}

}  // namespace vtol
