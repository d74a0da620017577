#include "vtolpilot/record/flight_dir.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/record/adc_writer.hpp"
#include "vtolpilot/record/frame_writer.hpp"

namespace vtol {

namespace {
Error io_error(const std::string& what) {
  return make_error(ErrorCode::kIo, what + ": " + std::strerror(errno));
}
}  // namespace

std::string format_flight_meta(const FlightMeta& meta) {
  tinyxml2::XMLDocument doc;
  tinyxml2::XMLElement* root = doc.NewElement("flight");
  doc.InsertFirstChild(root);
  root->SetAttribute("format_version", meta.format_version);
  root->SetAttribute("epoch_offset_us", static_cast<int64_t>(meta.epoch_offset_us));
  root->SetAttribute("producer", meta.producer.c_str());
  root->SetAttribute("source", meta.source.c_str());
  tinyxml2::XMLPrinter out;
  doc.Print(&out);
  return out.CStr();
}

Expected<FlightMeta> parse_flight_meta(const std::string& text, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    return make_error(ErrorCode::kNotFound,
                      source + ": not a flight directory (" + doc.ErrorStr() + ")");
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  FlightMeta meta;
  int64_t offset = 0;
  if (root == nullptr || std::strcmp(root->Name(), "flight") != 0 ||
      root->QueryIntAttribute("format_version", &meta.format_version) != tinyxml2::XML_SUCCESS ||
      root->QueryInt64Attribute("epoch_offset_us", &offset) != tinyxml2::XML_SUCCESS) {
    return make_error(ErrorCode::kInvalidArgument,
                      source + ": needs <flight format_version=… epoch_offset_us=…>");
  }
  if (meta.format_version != kFlightFormatVersion) {
    return make_error(ErrorCode::kUnsupported,
                      source + ": format version " + std::to_string(meta.format_version) +
                          ", this build reads " + std::to_string(kFlightFormatVersion));
  }
  meta.epoch_offset_us = offset;
  if (const char* p = root->Attribute("producer")) meta.producer = p;
  if (const char* s = root->Attribute("source")) meta.source = s;
  // Names, written by us: a control character (&#13;) is damage, and one the writer could not
  // give back (XML turns a written '\r' into '\n').
  for (const std::string* name : {&meta.producer, &meta.source}) {
    if (std::any_of(name->begin(), name->end(),
                    [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
      return make_error(ErrorCode::kInvalidArgument,
                        source + ": producer and source may not hold control characters");
    }
  }
  return meta;
}

Status write_flight_meta(const std::string& dir, const FlightMeta& meta) {
  const std::string path = FlightPaths{dir}.meta();
  std::ofstream out(path, std::ios::binary);
  out << format_flight_meta(meta);
  out.close();
  if (!out) return io_error("cannot write " + path);
  return ok_status();
}

Expected<FlightMeta> read_flight_meta(const std::string& dir) {
  const std::string path = FlightPaths{dir}.meta();
  const Expected<std::string> text = csv::read_file(path);
  if (!text) {
    return make_error(ErrorCode::kNotFound,
                      path + ": not a flight directory (" + text.error().message + ")");
  }
  return parse_flight_meta(*text, path);
}

Expected<std::unique_ptr<FlightRecorder>> FlightRecorder::open(
    const std::string& dir, const RecordOptions& options, RecorderContents contents,
    const FlightMeta& meta, const std::string& effective_config_xml) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot create " + dir + ": " + ec.message());
  std::unique_ptr<FlightRecorder> r(new FlightRecorder());
  r->paths_ = FlightPaths{dir};
  r->meta_ = meta;
  if (Status s = write_flight_meta(dir, meta); !s) return s.error();
  {
    std::ofstream config(r->paths_.config(), std::ios::binary);
    config << effective_config_xml;
    if (!config) return io_error("cannot write " + r->paths_.config());
  }
  if (contents.sensors) {
    const FrameFormat format = options.frames == "png" ? FrameFormat::kPng : FrameFormat::kJpeg;
    Expected<FrameWriter> frames =
        FrameWriter::open(dir, format, options.jpeg_quality, options.encoders);
    if (!frames) return frames.error();
    r->frames_ = std::make_unique<FrameWriter>(std::move(frames).value());
    Expected<AdcWriter> adc = AdcWriter::open(r->paths_.adc());
    if (!adc) return adc.error();
    r->adc_ = std::make_unique<AdcWriter>(std::move(adc).value());
  }
  Expected<mavlink::TlogWriter> tlog = mavlink::TlogWriter::open(r->paths_.tlog());
  if (!tlog) return tlog.error();
  r->tlog_.emplace(std::move(tlog).value());
  r->decisions_ = std::fopen(r->paths_.decisions().c_str(), "wb");
  if (r->decisions_ == nullptr) return io_error("cannot write " + r->paths_.decisions());
  return r;
}

FlightRecorder::~FlightRecorder() {
  if (decisions_ != nullptr) std::fclose(decisions_);
}

Status FlightRecorder::frame(const Frame& frame) {
  return frames_ ? frames_->write(frame) : ok_status();
}

Status FlightRecorder::adc(const AdcSample& sample) {
  // A recording replayed faster than it was sampled hands out the same row twice: keep one.
  if (!adc_ || (last_adc_t_us_ && sample.t_us <= *last_adc_t_us_)) return ok_status();
  last_adc_t_us_ = sample.t_us;
  return adc_->write(sample);
}

Status FlightRecorder::link_frame(TimeUs t_us, const std::vector<std::uint8_t>& raw) {
  return tlog_->write(t_us + meta_.epoch_offset_us, raw);
}

Status FlightRecorder::decision(const std::string& json_line) {
  if (std::fputs(json_line.c_str(), decisions_) < 0 || std::fputc('\n', decisions_) < 0) {
    return io_error("cannot write " + paths_.decisions());
  }
  return ok_status();
}

Status FlightRecorder::flush() {
  if (frames_) {
    if (Status s = frames_->flush(); !s) return s;
  }
  if (adc_) {
    if (Status s = adc_->flush(); !s) return s;
  }
  if (Status s = tlog_->flush(); !s) return s;
  if (std::fflush(decisions_) != 0) return io_error("cannot flush " + paths_.decisions());
  return ok_status();
}

Status FlightRecorder::flush_if_due(TimeUs now_us, TimeUs interval_us) {
  if (last_flush_us_ && now_us - *last_flush_us_ < interval_us) return ok_status();
  last_flush_us_ = now_us;
  return flush();
}

Status FlightRecorder::finish(const std::string& timing_json) {
  if (frames_) {
    if (Status s = frames_->wait_written(); !s) return s;
  }
  if (Status s = flush(); !s) return s;
  std::ofstream timing(paths_.timing(), std::ios::binary);
  timing << timing_json << '\n';
  if (!timing) return io_error("cannot write " + paths_.timing());
  return ok_status();
}

}  // namespace vtol
