#include "vtolpilot/app/cmd_flow.hpp"

#include <cstdio>
#include <filesystem>
#include <optional>
#include <ostream>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/app/frame_source.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/loop/decision_log.hpp"
#include "vtolpilot/vision/camera_model.hpp"
#include "vtolpilot/vision/foe.hpp"
#include "vtolpilot/vision/optical_flow.hpp"

namespace vtol {

const char* const kUsageFlow =
    "usage: vtolpilot flow --config FILE --input VIDEO|DIR [--json] [--annotate OUT]\n"
    "\n"
    "Runs the optical-flow stage (Lucas–Kanade, focus of expansion by the source design's\n"
    "method and by robust least squares, divergence, time-to-contact) over a video or the\n"
    "images of a directory in name order, with the <flow> and camera lens settings of FILE.\n"
    "Frame times come from a frames.csv in DIR when there is one, else from the video's frame\n"
    "rate or the configured camera rate. With frames.csv's optional roll, pitch and yaw\n"
    "columns (rad, docs/replay-format.md) the flow is derotated with the body rates between\n"
    "consecutive frames' attitudes, and with its height column (m) too the ground velocity\n"
    "is estimated; without them flow is not derotated.\n"
    "\n"
    "  --json          one JSON object per frame: frame, file, t_us, tracked, foe_design\n"
    "                  {valid,u,v}, foe_lsq {valid,u,v,inliers}, divergence (1/s), tau_s, ms\n"
    "                  (null when not measurable); with attitude and height columns also\n"
    "                  derotated and v_body {x,y,z} (m/s, body FRD, or null)\n"
    "  --annotate OUT  write each frame to the directory OUT (created) as PNG with the flow\n"
    "                  vectors (green, drawn 4× long), the design FOE (yellow cross) and the\n"
    "                  least-squares FOE (magenta circle)\n";

namespace {

bool attitude_complete(const FrameAttitude& a) {
  return a.roll_rad && a.pitch_rad && a.yaw_rad;
}

// Body rates (FRD) of the rotation from attitude a to attitude b over dt.
BodyRates body_rates_between(const FrameAttitude& a, const FrameAttitude& b, TimeUs dt_us) {
  const Eigen::Matrix3d R_a = CameraModel::rotation_ned_body(*a.roll_rad, *a.pitch_rad, *a.yaw_rad);
  const Eigen::Matrix3d R_b = CameraModel::rotation_ned_body(*b.roll_rad, *b.pitch_rad, *b.yaw_rad);
  const Eigen::AngleAxisd step(R_a.transpose() * R_b);  // body a → body b, in body a
  const Eigen::Vector3d w = step.axis() * step.angle() / (static_cast<double>(dt_us) * 1e-6);
  return BodyRates{w.x(), w.y(), w.z()};
}

int flow_usage_error(std::ostream& err, const std::string& message) {
  err << "vtolpilot flow: " << message << " (see 'vtolpilot flow --help')\n";
  return kExitUsage;
}

void annotate(cv::Mat& image, const FlowResult& r) {
  for (const FlowVector& f : r.vectors) {
    const cv::Point2d p0(f.p0_px.x(), f.p0_px.y()), p1(f.p1_px.x(), f.p1_px.y());
    cv::line(image, p1, p1 + 4 * (p1 - p0), cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
    cv::circle(image, p1, 1, cv::Scalar(0, 160, 0), cv::FILLED);
  }
  if (r.foe_design.valid) {
    cv::drawMarker(image, cv::Point2d(r.foe_design.u_px, r.foe_design.v_px),
                   cv::Scalar(0, 255, 255), cv::MARKER_CROSS, 24, 2);
  }
  if (r.foe_lsq.valid) {
    cv::circle(image, cv::Point2d(r.foe_lsq.u_px, r.foe_lsq.v_px), 10, cv::Scalar(255, 0, 255), 2,
               cv::LINE_AA);
  }
  char text[160];
  std::snprintf(
      text, sizeof text, "pts %d  tau %s", r.tracked,
      r.divergence.valid ? (std::to_string(r.divergence.tau_s).substr(0, 6) + " s").c_str() : "-");
  cv::putText(image, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

int cmd_flow(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args = CommandArgs::parse(argv, {"config", "input", "annotate"}, {"json"});
  if (!args) return flow_usage_error(err, args.error().message);
  if (!args->has("config")) return flow_usage_error(err, "--config FILE is required");
  if (!args->has("input")) return flow_usage_error(err, "--input VIDEO|DIR is required");
  Expected<SimConfig> config = load_config(args->get("config"));
  if (!config) {
    err << config.error().message << "\n";
    return kExitUsage;
  }
  Expected<FrameSource> source = FrameSource::open(args->get("input"), config->camera.rate_hz);
  if (!source) {
    const bool missing = source.error().code == ErrorCode::kNotFound;
    if (missing) return flow_usage_error(err, source.error().message);
    // A frames directory that cannot be read (a malformed frames.csv: FILE:LINE) is bad input.
    err << "vtolpilot flow: " << source.error().message << "\n";
    return kExitUsage;
  }
  const bool json = args->has("json");
  const std::string annotate_dir = args->get("annotate");
  if (!annotate_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(annotate_dir, ec);
    if (ec) {
      err << "vtolpilot flow: cannot create " << annotate_dir << ": " << ec.message() << "\n";
      return kExitFailed;
    }
  }

  FlowTracker tracker(config->flow, config->lens, config->mount);
  const MonotonicClock clock;  // the command measures the pure stage; the stage reads no clock
  cv::Mat image;
  std::string file;
  TimeUs t_us = 0;
  std::size_t frames = 0;
  double total_ms = 0;
  std::optional<FrameAttitude> previous;
  TimeUs previous_t_us = 0;
  std::optional<CameraModel> camera;
  while (true) {
    Expected<bool> more = source->next(image, file, t_us);
    if (!more) {
      err << "vtolpilot flow: " << more.error().message << "\n";
      return kExitFailed;
    }
    if (!*more) break;
    const std::size_t frame = source->index() - 1;
    // Body rates from the attitudes of this frame and the previous one, when frames.csv has
    // them: the mean rotation rate over the interval the flow spans.
    const FrameAttitude attitude = source->attitude();
    std::optional<BodyRates> rates;
    if (previous && attitude_complete(attitude) && t_us > previous_t_us) {
      rates = body_rates_between(*previous, attitude, t_us - previous_t_us);
    }
    previous = attitude_complete(attitude) ? std::optional<FrameAttitude>(attitude) : std::nullopt;
    previous_t_us = t_us;
    const TimeUs start_us = clock.now_us();
    const FlowResult r = tracker.track(image, t_us, rates);
    const double ms = static_cast<double>(clock.now_us() - start_us) * 1e-3;
    std::optional<GroundVelocity> ground;
    if (r.has_flow && r.derotated && attitude.height_m && attitude_complete(attitude)) {
      if (!camera || camera->width_px() != image.cols || camera->height_px() != image.rows) {
        camera.emplace(config->lens, config->mount, image.cols, image.rows);
      }
      ground = estimate_ground_velocity(r.vectors, r.dt_s, *attitude.height_m, *attitude.roll_rad,
                                        *attitude.pitch_rad, *camera);
    }
    total_ms += ms;
    ++frames;
    if (json) {
      JsonObject o;
      o.field("frame", static_cast<std::uint64_t>(frame)).field("file", file).field("t_us", t_us);
      add_flow_fields(o, r);
      if (source->has_attitude_columns()) o.field("derotated", r.derotated);
      if (ground && ground->valid) {
        JsonObject v;
        v.field("x", ground->v_body_m_s.x())
            .field("y", ground->v_body_m_s.y())
            .field("z", ground->v_body_m_s.z());
        o.field("v_body", v);
      } else if (source->has_height_column() && source->has_attitude_columns()) {
        o.null_field("v_body");
      }
      o.field("ms", ms);
      out << o.str() << "\n";
    } else {
      char line[320];
      auto foe_text = [](const FoeEstimate& f) {
        char b[48];
        if (f.valid)
          std::snprintf(b, sizeof b, "(%.1f, %.1f)", f.u_px, f.v_px);
        else
          std::snprintf(b, sizeof b, "-");
        return std::string(b);
      };
      std::snprintf(
          line, sizeof line,
          "frame %zu %s: %d points, FOE design %s, lsq %s (%d inliers), "
          "divergence %s, tau %s, %.2f ms\n",
          frame, file.c_str(), r.tracked, foe_text(r.foe_design).c_str(),
          foe_text(r.foe_lsq).c_str(), r.foe_lsq.inliers,
          r.divergence.valid ? std::to_string(r.divergence.divergence_per_s).c_str() : "-",
          r.divergence.valid ? std::to_string(r.divergence.tau_s).c_str() : "-", ms);
      out << line;
    }
    if (!annotate_dir.empty()) {
      cv::Mat drawn = image.clone();
      annotate(drawn, r);
      char name[32];
      std::snprintf(name, sizeof name, "%06zu", frame);
      const std::string stem = source->is_video() ? std::string("frame_") + name
                                                  : std::filesystem::path(file).stem().string();
      const std::string path = (std::filesystem::path(annotate_dir) / (stem + ".png")).string();
      if (!cv::imwrite(path, drawn)) {
        err << "vtolpilot flow: cannot write " << path << "\n";
        return kExitFailed;
      }
    }
  }
  if (!json) {
    char line[128];
    std::snprintf(line, sizeof line, "%zu frames, %.2f ms per frame\n", frames,
                  frames ? total_ms / static_cast<double>(frames) : 0.0);
    out << line;
  }
  return kExitOk;
}

}  // namespace vtol
