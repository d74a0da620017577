#include "vtolpilot/vision/hsv.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vtol {

void describe(config::Schema& s, HsvProfile& o) {
  s.text("name", o.name, "Profile name (indoor, outdoor, sunny...), selected by <detector hsv>");
  s.integer("h_low", o.h_low, 0, 179, "Lowest hue (OpenCV 0..179); above h_high means wrap at 0");
  s.integer("h_high", o.h_high, 0, 179, "Highest hue");
  s.integer("s_low", o.s_low, 0, 255, "Lowest saturation");
  s.integer("s_high", o.s_high, 0, 255, "Highest saturation");
  s.integer("v_low", o.v_low, 0, 255, "Lowest value (brightness)");
  s.integer("v_high", o.v_high, 0, 255, "Highest value");
  s.require(o.s_low <= o.s_high && o.v_low <= o.v_high,
            "hsv_profile '" + o.name + "': s_low/v_low must not exceed s_high/v_high");
}

std::vector<HsvProfile> default_hsv_profiles() {
  return {HsvProfile{"indoor", 170, 10, 90, 255, 60, 255},
          HsvProfile{"outdoor", 165, 15, 70, 255, 40, 255}};
}

const HsvProfile* find_hsv_profile(const std::vector<HsvProfile>& profiles,
                                   const std::string& name) {
  for (const HsvProfile& p : profiles) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

void hsv_threshold(const cv::Mat& hsv, const HsvProfile& p, cv::Mat& mask) {
  if (p.h_low <= p.h_high) {
    cv::inRange(hsv, cv::Scalar(p.h_low, p.s_low, p.v_low),
                cv::Scalar(p.h_high, p.s_high, p.v_high), mask);
    return;
  }
  cv::Mat upper;
  cv::inRange(hsv, cv::Scalar(p.h_low, p.s_low, p.v_low), cv::Scalar(179, p.s_high, p.v_high),
              mask);
  cv::inRange(hsv, cv::Scalar(0, p.s_low, p.v_low), cv::Scalar(p.h_high, p.s_high, p.v_high),
              upper);
  cv::bitwise_or(mask, upper, mask);
}

std::string hsv_profile_xml(const HsvProfile& p) {
  return "<hsv_profile name=\"" + p.name + "\" h_low=\"" + std::to_string(p.h_low) +
         "\" h_high=\"" + std::to_string(p.h_high) + "\" s_low=\"" + std::to_string(p.s_low) +
         "\" s_high=\"" + std::to_string(p.s_high) + "\" v_low=\"" + std::to_string(p.v_low) +
         "\" v_high=\"" + std::to_string(p.v_high) + "\"/>";
}

namespace {

// Mask of the largest disc-like blob of saturated red-ish pixels, or empty.
cv::Mat dominant_red_disc(const cv::Mat& hsv) {
  cv::Mat mask;
  // Deliberately wide: the calibration is what narrows it down.
  hsv_threshold(hsv, HsvProfile{"probe", 150, 25, 70, 255, 35, 255}, mask);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = -1, best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < 80) continue;
    const double aspect = static_cast<double>(std::min(w, h)) / std::max(w, h);
    const double fill = area / (CV_PI * 0.25 * w * h);  // 1 for a filled ellipse
    if (aspect < 0.6 || fill < 0.8 || fill > 1.15) continue;
    if (area > best_area) {
      best_area = area;
      best = i;
    }
  }
  if (best < 0) return cv::Mat();
  cv::Mat disc = labels == best;
  // Leave out the rim, where pad and ground mix.
  cv::erode(disc, disc, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  return disc;
}

int percentile(std::vector<int>& values, double p) {
  const auto k = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace

Expected<HsvProfile> calibrate_hsv(const std::vector<cv::Mat>& frames_bgr,
                                   const std::optional<cv::Rect>& roi, const std::string& name) {
  std::vector<int> hue, sat, val;  // hue unwrapped around 180 so that red is contiguous
  for (const cv::Mat& bgr : frames_bgr) {
    if (bgr.empty() || bgr.type() != CV_8UC3) continue;
    cv::Mat hsv;
    cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
    cv::Mat select;
    if (roi) {
      const cv::Rect r = *roi & cv::Rect(0, 0, bgr.cols, bgr.rows);
      if (r.area() == 0) continue;
      select = cv::Mat::zeros(bgr.size(), CV_8U);
      // 80 % of the inscribed ellipse: a hand-drawn box is rarely tight.
      cv::ellipse(select, cv::Point(r.x + r.width / 2, r.y + r.height / 2),
                  cv::Size(std::max(1, r.width * 2 / 5), std::max(1, r.height * 2 / 5)), 0, 0, 360,
                  cv::Scalar(255), cv::FILLED);
    } else {
      select = dominant_red_disc(hsv);
      if (select.empty()) continue;
    }
    for (int y = 0; y < hsv.rows; ++y) {
      const auto* row = hsv.ptr<cv::Vec3b>(y);
      const auto* sel = select.ptr<uchar>(y);
      for (int x = 0; x < hsv.cols; ++x) {
        if (sel[x] == 0) continue;
        hue.push_back(row[x][0] < 90 ? row[x][0] + 180 : row[x][0]);
        sat.push_back(row[x][1]);
        val.push_back(row[x][2]);
      }
    }
  }
  if (hue.size() < 20) {
    return make_error(ErrorCode::kNotFound,
                      roi ? "no pixels inside the given rectangle"
                          : "no saturated red-ish disc found in any frame (try --roi x,y,w,h)");
  }
  // Ground caught at the edge of the selection: keep the hues near the dominant one.
  {
    std::vector<int> h = hue;
    const int median = percentile(h, 0.5);
    std::vector<int> hk, sk, vk;
    for (std::size_t i = 0; i < hue.size(); ++i) {
      if (std::abs(hue[i] - median) > 25) continue;
      hk.push_back(hue[i]);
      sk.push_back(sat[i]);
      vk.push_back(val[i]);
    }
    hue.swap(hk);
    sat.swap(sk);
    val.swap(vk);
  }
  constexpr int kHueMargin = 6;
  const int h_lo = percentile(hue, 0.01) - kHueMargin;
  const int h_hi = percentile(hue, 0.99) + kHueMargin;
  HsvProfile p;
  p.name = name;
  if (h_hi - h_lo >= 179) {
    p.h_low = 0;
    p.h_high = 179;
  } else {
    p.h_low = ((h_lo % 180) + 180) % 180;
    p.h_high = h_hi % 180;
  }
  // Shadows and glare darken and wash out the pad more than the calibration frames show.
  p.s_low = std::clamp(static_cast<int>(std::lround(0.7 * percentile(sat, 0.01))), 30, 255);
  p.v_low = std::clamp(static_cast<int>(std::lround(0.6 * percentile(val, 0.01))), 20, 255);
  p.s_high = 255;
  p.v_high = 255;
  return p;
}

}  // namespace vtol
