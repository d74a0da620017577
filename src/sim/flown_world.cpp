#include "vtolpilot/sim/flown_world.hpp"

namespace vtol {

namespace {

class SimCamera final : public Camera {
 public:
  explicit SimCamera(FlownWorld& world) : Camera("camera (sim)", HealthOptions{}), world_(world) {}
  Expected<Frame> grab() override {
    std::optional<Frame> frame = world_.next_frame();
    if (!frame) {
      Error e = make_error(ErrorCode::kTimeout, "camera (sim): stalled");
      mutable_health().on_failure(world_.now_us(), e);
      return e;
    }
    mutable_health().on_success(world_.now_us());
    return std::move(*frame);
  }

 protected:
  Status do_open() override { return ok_status(); }

 private:
  FlownWorld& world_;
};

class SimAdc final : public Adc {
 public:
  explicit SimAdc(FlownWorld& world) : Adc("adc (sim)", HealthOptions{}), world_(world) {}
  Expected<AdcSample> read(TimeUs now_us) override {
    AdcSample s = world_.adc_sample(now_us);
    mutable_health().on_success(now_us);
    return s;
  }

 protected:
  Status do_open() override { return ok_status(); }

 private:
  FlownWorld& world_;
};

}  // namespace

std::unique_ptr<Camera> make_sim_camera(FlownWorld& world) {
  return std::make_unique<SimCamera>(world);
}
std::unique_ptr<Adc> make_sim_adc(FlownWorld& world) {
  return std::make_unique<SimAdc>(world);
}

}  // namespace vtol
