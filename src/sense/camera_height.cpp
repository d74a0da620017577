#include "vtolpilot/sense/camera_height.hpp"

#include <algorithm>

namespace vtol {

namespace {
// 1σ of a camera height from one sonar ground fit, before the height filter is valid: the fit is
// centimetre-exact on flat ground, this allows for grass, slopes and an unfiltered spike.
constexpr double kUnfilteredHeightSigma_m = 0.1;
}  // namespace

std::optional<double> camera_height_m(const CameraHeightSources& s, double mount_z_m,
                                      double standing_height_m) {
  const HeightEstimate& h = s.filtered;
  if (h.valid) return h.height_m - mount_z_m;
  if (s.ground && s.ground->valid) return s.ground->height_m - mount_z_m;
  if (s.standing) return standing_height_m - mount_z_m;
  if (h.started && h.fc_bias_known && s.fc_alive) return h.height_m - mount_z_m;
  return std::nullopt;
}

bool standing_on_legs(const std::vector<SonarRange>& legs, bool fc_on_ground_or_disarmed) {
  if (legs.empty()) return false;
  for (const SonarRange& leg : legs) {
    if (leg.status != SonarStatus::kBelowRange) return false;
  }
  return fc_on_ground_or_disarmed;
}

double camera_height_sigma_m(const HeightEstimate& h) {
  if (h.valid) return h.height_sigma_m();
  if (h.started) return std::max(h.height_sigma_m(), kUnfilteredHeightSigma_m);
  return kUnfilteredHeightSigma_m;
}

}  // namespace vtol
