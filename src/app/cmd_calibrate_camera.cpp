#include "vtolpilot/app/cmd_calibrate_camera.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/vision/calibration.hpp"

namespace vtol {

const char* const kUsageCalibrateCamera =
    "usage: vtolpilot calibrate camera --images DIR --board WxH --square M [--config FILE]\n"
    "                                  [--out FILE]\n"
    "Fits a Kannala-Brandt fisheye model (cv::fisheye) to chessboard images: every image of DIR\n"
    "(.png .jpg .jpeg .bmp .tif .tiff .pgm .ppm, in name order) where the whole board is found\n"
    "is one view; at least 3 are needed. Prints the per-image result, the RMS reprojection error\n"
    "and the parameters, and writes the <camera><lens .../></camera> block to --out (default:\n"
    "stdout) to paste into the configuration.\n"
    "  --board WxH    inner corners of the board (a 10x7-square board is 9x6)\n"
    "  --square M     side of a square in metres (does not change the intrinsics)\n"
    "  --config FILE  take the field of view and the expected frame size from it\n";

namespace {

int usage_error(std::ostream& err, const std::string& message) {
  err << "vtolpilot calibrate camera: " << message
      << " (see 'vtolpilot calibrate camera --help')\n";
  return kExitUsage;
}

bool parse_board(const std::string& text, int& cols, int& rows) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos) return false;
  char* end = nullptr;
  const long c = std::strtol(text.c_str(), &end, 10);
  if (end != text.c_str() + x) return false;
  const long r = std::strtol(text.c_str() + x + 1, &end, 10);
  if (*end != '\0' || end == text.c_str() + x + 1) return false;
  if (c < 2 || r < 2 || c > 100 || r > 100) return false;
  cols = static_cast<int>(c);
  rows = static_cast<int>(r);
  return true;
}

bool is_image_name(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"}) {
    if (ext == e) return true;
  }
  return false;
}

}  // namespace

int cmd_calibrate_camera(const std::vector<std::string>& argv, std::ostream& out,
                         std::ostream& err) {
  Expected<CommandArgs> args =
      CommandArgs::parse(argv, {"images", "board", "square", "config", "out"}, {});
  if (!args) return usage_error(err, args.error().message);
  for (const char* required : {"images", "board", "square"}) {
    if (!args->has(required))
      return usage_error(err, std::string("--") + required + " is required");
  }
  ChessboardSpec board;
  if (!parse_board(args->get("board"), board.cols, board.rows)) {
    return usage_error(
        err, "--board needs inner corners as WxH (e.g. 9x6), got '" + args->get("board") + "'");
  }
  {
    const std::string text = args->get("square");
    char* end = nullptr;
    board.square_m = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !(board.square_m > 0) || board.square_m > 10) {
      return usage_error(err, "--square needs metres in (0, 10], got '" + text + "'");
    }
  }
  Config config;
  if (args->has("config")) {
    Expected<SimConfig> loaded = load_config(args->get("config"));
    if (!loaded) {
      err << loaded.error().message << "\n";
      return kExitUsage;
    }
    config = *loaded;
  }

  const std::filesystem::path dir = args->get("images");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    return usage_error(err, "--images: '" + dir.string() + "' is not a directory");
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && is_image_name(entry.path())) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return usage_error(err, "no images in '" + dir.string() + "'");

  std::vector<std::vector<cv::Point2f>> views;
  cv::Size size;
  for (const auto& file : files) {
    const cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    const std::string name = file.filename().string();
    if (image.empty()) {
      out << name << ": unreadable, skipped\n";
      continue;
    }
    if (size.empty()) size = image.size();
    if (image.size() != size) {
      out << name << ": " << image.cols << "x" << image.rows << ", not " << size.width << "x"
          << size.height << " like the first image, skipped\n";
      continue;
    }
    std::optional<std::vector<cv::Point2f>> corners = find_chessboard(image, board);
    out << name << ": " << (corners ? "board found" : "no board") << "\n";
    if (corners) views.push_back(std::move(*corners));
  }
  if (args->has("config") &&
      (size.width != config.camera.width_px || size.height != config.camera.height_px)) {
    out << "warning: the images are " << size.width << "x" << size.height
        << ", the configured camera " << config.camera.width_px << "x" << config.camera.height_px
        << "\n";
  }
  Expected<FisheyeCalibration> fit = calibrate_fisheye(views, board, size, config.lens);
  if (!fit) {
    err << "vtolpilot calibrate camera: " << fit.error().message << "\n";
    return kExitFailed;
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "views: %d of %zu images, %dx%d\nRMS reprojection error: %.4f px (max %.4f px)\n"
                "fx %.4f px  fy %.4f px  cx %.4f px  cy %.4f px\n"
                "k1 %.8g  k2 %.8g  k3 %.8g  k4 %.8g\n",
                fit->views, files.size(), size.width, size.height, fit->rms_px, fit->max_error_px,
                fit->lens.fx_px, fit->lens.fy_px, fit->lens.cx_px, fit->lens.cy_px, fit->lens.k1,
                fit->lens.k2, fit->lens.k3, fit->lens.k4);
  out << line;
  const std::string block = camera_lens_xml(fit->lens);
  if (!args->has("out")) {
    out << block;
    return kExitOk;
  }
  std::ofstream file(args->get("out"));
  file << block;
  file.close();
  if (!file) {
    err << "vtolpilot calibrate camera: cannot write '" << args->get("out") << "'\n";
    return kExitFailed;
  }
  out << "wrote " << args->get("out") << "\n";
  return kExitOk;
}

}  // namespace vtol
