// The PNG plots of `vtolpilot sim` over a Monte-Carlo's runs: a top view of the trajectories
// with the pads and a touchdown inset, the true height over time with the state changes, and a
// histogram of the touchdown errors. Drawn with OpenCV's imgproc on white, written with
// imgcodecs; data are mapped to pixels by PlotAxes (linear, y up), tick steps are 1, 2 or 5 ×
// 10^k.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/sim/report.hpp"

namespace vtol {

// Image sizes of the plots (width × height, px).
inline constexpr int kTopViewWidthPx = 1000, kTopViewHeightPx = 800;
inline constexpr int kHeightPlotWidthPx = 1000, kHeightPlotHeightPx = 500;
inline constexpr int kHistogramWidthPx = 800, kHistogramHeightPx = 500;
inline constexpr int kProfilePlotWidthPx = 1100, kProfilePlotHeightPx = 600;

// A plot's data → pixel mapping: x to the right, y up.
struct PlotAxes {
  cv::Rect area_px;  // the plot area inside the image
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  cv::Point2d to_px(double x, double y) const;
};
// North/east box lo..hi (metres) onto area_px with equal scale (x = east, y = north): the box
// plus a 10 % margin, at least 2 m across, centred.
PlotAxes equal_scale_ne_axes(const Eigen::Vector2d& lo_ne_m, const Eigen::Vector2d& hi_ne_m,
                             const cv::Rect& area_px);
// The top view's mapping (x = east, y = north, metres; equal scale on both): every trajectory
// and every pad disc plus a margin, at least 2 m across.
PlotAxes top_view_axes(const std::vector<RunResult>& runs, double pad_radius_m);

// Writes into dir (created if missing):
//   top_view.png   north/east of every trajectory (north up, east right), each run's pad disc
//                  (red, pad_radius_m), run ends marked by outcome, metre grid, legend
//   height.png     true height over time of every run, state changes marked in state colours
//   error_hist.png touchdown errors of the landed runs (take-off drift of reached runs when
//                  none landed) with mean/p95/max lines and the 0.10/0.20/0.30 m targets
//   terrain following (the first run with follow ticks, from those ticks):
//   terrain_profile.png  along the path: the true ground, the map points within 1 m of the path
//                  (side view), the ground the height used puts under the vehicle, the
//                  vehicle, ground + target and the setpoint; below, the source each tick used
//   terrain_map.png the map's points at the run's end from above, coloured by height, the path
// Lines are coloured by outcome; red is only ever the pad.
Status write_plots(const std::string& dir, const std::vector<RunResult>& runs,
                   double pad_radius_m = 0.75);

}  // namespace vtol
