#include "vtolpilot/app/cmd_padsize.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/vision/camera_model.hpp"

namespace vtol {

const char* const kUsagePadsize =
    "usage: vtolpilot padsize [--config FILE] [--radius M] [--heights H,H,...] [--offsets "
    "X,X,...]\n"
    "                         [--render OUT.png [--height H] [--offset X] [--image IN]]\n"
    "The landing pad's apparent radius in pixels through the configured camera (lens, mount,\n"
    "frame size; built-in defaults without --config), for a level vehicle at each height above\n"
    "the ground with the pad centre at each offset ahead of it (along body x). The radius is\n"
    "the mean distance of the projected rim from its centroid (min and max beside it); 'in view'\n"
    "says whether the whole rim is within the field of view and on the sensor.\n"
    "  --radius M        pad radius in metres (default 0.75)\n"
    "  --heights LIST    heights in metres (default 2,5,7)\n"
    "  --offsets LIST    lateral offsets in metres (default 0,5,10)\n"
    "  --render OUT.png  draw the reprojected pad outlines at one height (--height, default the\n"
    "                    first of --heights) for --offset X or every offset, with the edge of the\n"
    "                    field of view, on a grey frame or on --image IN (the camera's size)\n";

namespace {

int usage_error(std::ostream& err, const std::string& message) {
  err << "vtolpilot padsize: " << message << " (see 'vtolpilot padsize --help')\n";
  return kExitUsage;
}

Expected<double> parse_number(const std::string& name, const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "--" + name + " needs a number in metres, got '" + text + "'");
  }
  return value;
}

Expected<std::vector<double>> parse_list(const std::string& name, const std::string& text) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    Expected<double> v = parse_number(name, item);
    if (!v) return v.error();
    values.push_back(*v);
  }
  if (values.empty()) return make_error(ErrorCode::kInvalidArgument, "--" + name + " is empty");
  return values;
}

std::vector<cv::Point> to_points(const std::vector<Eigen::Vector2d>& pixels) {
  std::vector<cv::Point> points;
  constexpr int kShift = 4;  // sub-pixel drawing: 1/16 px
  for (const Eigen::Vector2d& p : pixels) {
    points.emplace_back(static_cast<int>(std::lround(p.x() * (1 << kShift))),
                        static_cast<int>(std::lround(p.y() * (1 << kShift))));
  }
  return points;
}

}  // namespace

int cmd_padsize(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args = CommandArgs::parse(
      argv, {"config", "radius", "heights", "offsets", "render", "height", "offset", "image"}, {});
  if (!args) return usage_error(err, args.error().message);

  Config config;
  if (args->has("config")) {
    Expected<SimConfig> loaded = load_config(args->get("config"));
    if (!loaded) {
      err << loaded.error().message << "\n";
      return kExitUsage;
    }
    config = *loaded;
  }
  Expected<double> radius = parse_number("radius", args->get("radius", "0.75"));
  if (!radius) return usage_error(err, radius.error().message);
  if (!(*radius > 0)) return usage_error(err, "--radius must be above zero");
  Expected<std::vector<double>> heights = parse_list("heights", args->get("heights", "2,5,7"));
  if (!heights) return usage_error(err, heights.error().message);
  for (double h : *heights) {
    if (!(h > 0)) return usage_error(err, "--heights must be above zero");
  }
  Expected<std::vector<double>> offsets = parse_list("offsets", args->get("offsets", "0,5,10"));
  if (!offsets) return usage_error(err, offsets.error().message);

  const CameraModel model(config.lens, config.mount, config.camera.width_px,
                          config.camera.height_px);
  char line[160];
  std::snprintf(line, sizeof line, "camera: %s, %dx%d, fov %.1f deg; pad radius %.3f m\n",
                config.lens.model.c_str(), model.width_px(), model.height_px(),
                config.lens.fov_rad * 180 / M_PI, *radius);
  out << line;
  out << "height_m  offset_m  radius_px  min_px  max_px  centre_u  centre_v  in_view\n";
  for (double h : *heights) {
    for (double x : *offsets) {
      const PadAppearance pad = pad_apparent_radius_px(model, *radius, h, x);
      const double cu = pad.centre_px ? pad.centre_px->x() : NAN;
      const double cv = pad.centre_px ? pad.centre_px->y() : NAN;
      std::snprintf(line, sizeof line, "%8.2f  %8.2f  %9.1f  %6.1f  %6.1f  %8.1f  %8.1f  %s\n", h,
                    x, pad.mean_radius_px, pad.min_radius_px, pad.max_radius_px, cu, cv,
                    pad.whole_pad_in_view ? "yes" : (pad.whole_pad_in_fov ? "off-sensor" : "no"));
      out << line;
    }
  }

  if (!args->has("render")) {
    if (args->has("height") || args->has("offset") || args->has("image"))
      return usage_error(err, "--height, --offset and --image go with --render");
    return kExitOk;
  }
  double render_height = heights->front();
  if (args->has("height")) {
    Expected<double> h = parse_number("height", args->get("height"));
    if (!h) return usage_error(err, h.error().message);
    if (!(*h > 0)) return usage_error(err, "--height must be above zero");
    render_height = *h;
  }
  std::vector<double> render_offsets = *offsets;
  if (args->has("offset")) {
    Expected<double> x = parse_number("offset", args->get("offset"));
    if (!x) return usage_error(err, x.error().message);
    render_offsets = {*x};
  }
  cv::Mat image;
  if (args->has("image")) {
    image = cv::imread(args->get("image"), cv::IMREAD_COLOR);
    if (image.empty()) return usage_error(err, "cannot read image '" + args->get("image") + "'");
    if (image.cols != model.width_px() || image.rows != model.height_px()) {
      return usage_error(err, "--image is " + std::to_string(image.cols) + "x" +
                                  std::to_string(image.rows) + ", the camera " +
                                  std::to_string(model.width_px()) + "x" +
                                  std::to_string(model.height_px()));
    }
  } else {
    image = cv::Mat(model.height_px(), model.width_px(), CV_8UC3, cv::Scalar(128, 128, 128));
  }
  // The edge of the field of view, traced through the model (an ellipse for fx ≠ fy).
  std::vector<Eigen::Vector2d> edge;
  const double theta = model.max_theta_rad();
  for (int i = 0; i < 360; ++i) {
    const double phi = i * M_PI / 180;
    if (auto p = model.ray_to_pixel(Eigen::Vector3d(
            std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)))) {
      edge.push_back(*p);
    }
  }
  cv::polylines(image, std::vector<std::vector<cv::Point>>{to_points(edge)}, true,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA, 4);
  // The source design's colours: red, blue, green for 0, 5, 10 m.
  const cv::Scalar colours[] = {
      {0, 0, 255}, {255, 0, 0}, {0, 200, 0}, {0, 220, 220}, {220, 0, 220}};
  for (std::size_t i = 0; i < render_offsets.size(); ++i) {
    const PadAppearance pad =
        pad_apparent_radius_px(model, *radius, render_height, render_offsets[i], 360);
    const cv::Scalar colour = colours[i % 5];
    if (pad.rim_px.size() >= 2) {
      cv::polylines(image, std::vector<std::vector<cv::Point>>{to_points(pad.rim_px)},
                    pad.whole_pad_in_fov, colour, 1, cv::LINE_AA, 4);
    }
    if (pad.centre_px) {
      cv::drawMarker(image,
                     cv::Point(static_cast<int>(std::lround(pad.centre_px->x())),
                               static_cast<int>(std::lround(pad.centre_px->y()))),
                     colour, cv::MARKER_CROSS, 9, 1);
    }
  }
  std::snprintf(line, sizeof line, "h %.1f m, pad r %.2f m", render_height, *radius);
  cv::putText(image, line, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  const std::string path = args->get("render");
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception&) {
    written = false;  // an unknown extension throws; reported below like any failed write
  }
  if (!written) {
    err << "vtolpilot padsize: cannot write '" << path << "'\n";
    return kExitFailed;
  }
  out << "rendered: " << path << "\n";
  return kExitOk;
}

}  // namespace vtol
