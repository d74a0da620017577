// Colour thresholds for the pad mask, in OpenCV's HSV (H 0..179, S and V 0..255). Red straddles
// hue 0: a profile with h_low > h_high means the two ranges [h_low, 179] ∪ [0, h_high].
// Profiles are named (indoor, outdoor, sunny...) and stored in the XML as
//   <hsv_profile name="indoor" h_low="170" h_high="10" s_low="90" s_high="255" v_low="60"
//                v_high="255"/>
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/expected.hpp"

namespace vtol {

struct HsvProfile {
  std::string name = "indoor";
  int h_low = 170;
  int h_high = 10;
  int s_low = 90;
  int s_high = 255;
  int v_low = 60;
  int v_high = 255;
};
void describe(config::Schema& s, HsvProfile& o);

// The built-in profiles: indoor (artificial light, the pad fairly saturated) and outdoor
// (daylight washes the red out: wider hue, lower saturation floor).
std::vector<HsvProfile> default_hsv_profiles();

// The profile called `name`, or nullptr.
const HsvProfile* find_hsv_profile(const std::vector<HsvProfile>& profiles,
                                   const std::string& name);

// 255 where the HSV image (CV_8UC3) is within the thresholds, hue wrap-around included.
void hsv_threshold(const cv::Mat& hsv, const HsvProfile& profile, cv::Mat& mask);

// The profile as its XML element (one line, no trailing newline).
std::string hsv_profile_xml(const HsvProfile& profile);

// Proposes thresholds from frames (BGR) showing the pad: the pixels inside `roi` (its inscribed
// ellipse, so that a box drawn round the disc does not take in the ground at its corners), or,
// without roi, those of the dominant saturated red-ish disc of each frame. Hue, saturation and
// value limits come from robust percentiles of those pixels with a margin. Frames where no disc
// is found are skipped; an error if none gives pixels.
Expected<HsvProfile> calibrate_hsv(const std::vector<cv::Mat>& frames_bgr,
                                   const std::optional<cv::Rect>& roi, const std::string& name);

}  // namespace vtol
