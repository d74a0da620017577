// Property, on both flight stacks: over random flight controllers that refuse commands, disarm
// by themselves, take long to decide a landing or never do, and ignore setpoints while landed
// (ArduPilot), the flight logic never reports a take-off complete over a disarmed vehicle or one
// not at h1, never hands back (hold/BRAKE) while the vehicle is armed on the ground, and never
// ends a landing armed on the ground without asking for the land mode and warning critically.
// Fixed seeds: deterministic.
#include <gtest/gtest.h>

#include "flight_world.hpp"

namespace vtol {
namespace {

using test::World;

// A flight controller of the stack, with its quirks drawn from the seed, driving World's flags
// and the vehicle: what each stack does with our commands (see sim/fc_sim.hpp for the model the
// simulator uses; this one is cruder and more hostile).
struct RandomFc {
  FcStack stack = FcStack::kPx4;
  test::Rng rng;
  int detect_ticks = 10;    // land detector: on the ground this long (-1: never in guided)
  int ground_ticks = 0;     // on the ground, armed
  bool taking_off = false;  // ArduPilot NAV_TAKEOFF
  double refuse = 0.0;      // chance of refusing a command
  double spontaneous_disarm = 0.0;

  RandomFc(FcStack s, unsigned seed) : stack(s), rng(seed) {
    detect_ticks = rng.chance(0.2) ? -1 : static_cast<int>(rng.uniform(3, 40));
    refuse = rng.uniform(0, 0.3);
    spontaneous_disarm = rng.chance(0.3) ? rng.uniform(0, 0.01) : 0.0;
  }

  // After the flight logic's output of this tick has moved the world: the FC's reactions.
  void react(World& w, const FlightOutput& out) {
    FcState& fc = w.fc;
    fc.command_denied = false;
    const bool on_ground = w.height() <= w.contact_height + 1e-9;
    for (FlightCommand c : out.commands) {
      const bool refused = rng.chance(refuse);
      auto deny = [&fc](FcCommand what, std::uint8_t result) {
        fc.command_denied = true;
        fc.denied_command = what;
        fc.denied_result = result;
      };
      switch (c) {
        case FlightCommand::kRequestControl:
          if (refused)
            deny(FcCommand::kMode, 1);
          else
            fc.guided = true, fc.land_mode = false;
          break;
        case FlightCommand::kArm:
          if (refused || !on_ground)
            deny(FcCommand::kArm, 4);
          else
            fc.armed = true, ground_ticks = 0;
          break;
        case FlightCommand::kDisarm:
          if (fc.landed == LandedState::kOnGround && !refused)
            fc.armed = false;
          else
            deny(FcCommand::kDisarm, stack == FcStack::kPx4 ? 1 : 4);
          break;
        case FlightCommand::kLandMode:
          if (refused)
            deny(FcCommand::kMode, 4);
          else
            fc.guided = false, fc.land_mode = true, taking_off = false;
          break;
        case FlightCommand::kHandBack:
          if (refused)
            deny(FcCommand::kMode, 4);
          else
            fc.guided = false, fc.land_mode = false, taking_off = false;
          break;
        case FlightCommand::kTakeoff:
          if (refused || !fc.armed || !on_ground)
            deny(FcCommand::kTakeoff, 4);
          else
            taking_off = true;
          break;
      }
    }
    if (fc.armed && rng.chance(spontaneous_disarm)) fc.armed = false;
    // Flying: PX4 follows our setpoints in OFFBOARD; ArduPilot only once off the ground.
    const bool arducopter_grounded = stack == FcStack::kArduPilot && on_ground && !taking_off;
    w.follow = fc.armed && fc.guided && !arducopter_grounded;
    if (fc.armed && taking_off) w.p_ned.z() -= 0.15, w.follow = false;
    if (taking_off && w.height() > 2.0) taking_off = false;
    if (fc.armed && fc.land_mode && !on_ground)
      w.p_ned.z() = std::min(w.p_ned.z() + 0.05, -w.contact_height);
    if (!fc.armed) w.follow = false;
    // Land detector and auto-disarm.
    ground_ticks = fc.armed && on_ground ? ground_ticks + 1 : 0;
    const bool never = detect_ticks < 0 && fc.guided;
    const bool decided = !fc.armed || (!never && ground_ticks >= std::max(detect_ticks, 1));
    fc.landed = decided && on_ground ? LandedState::kOnGround
                : taking_off         ? LandedState::kTakingOff
                                     : LandedState::kInAir;
    if (on_ground && !fc.armed) fc.landed = LandedState::kOnGround;
    if (fc.armed && fc.landed == LandedState::kOnGround && (fc.land_mode || ground_ticks > 100))
      fc.armed = false;  // LAND disarms; DISARM_DELAY / COM_DISARM_LAND
  }
};

struct Outcomes {
  int takeoffs_complete = 0, landings_disarmed = 0, landings_left_in_land_mode = 0, aborts = 0;
};

void fly(FcStack stack, unsigned seed, bool takeoff, Outcomes& outcomes) {
  RandomFc fc(stack, seed);
  FlightLogic logic(test::quick_options());
  World w;
  w.fc.stack = stack;
  w.sonar_min_height_m = 0.6;
  if (takeoff) {
    w.p_ned = Eigen::Vector3d(0, 0, -w.contact_height);
    w.fc.armed = false;
    w.fc.guided = false;
    w.fc.landed = LandedState::kOnGround;
    w.start = default_start(LandingOptions{}, Eigen::Vector3d::Zero());
    test::run_ticks(logic, w, 3);
    w.request = FlightRequest::kTakeoff;
  } else {
    w.fc.guided = false;
    w.start = default_start(logic.options().landing, Eigen::Vector3d::Zero());
    w.request = FlightRequest::kLand;
  }
  bool engaged = false;
  for (int i = 0; i < 1500; ++i) {
    const FlightInput in = w.input();
    const FlightOutput out = logic.step(in);
    const bool armed_on_ground = in.fc.armed && w.height() <= w.contact_height + 1e-9;
    SCOPED_TRACE(std::string(to_string(out.state)) + " tick " + std::to_string(i));
    if (test::has_event(out, "take-off complete")) {
      EXPECT_TRUE(in.fc.armed);
      EXPECT_GE(w.height(), w.start.h1_m - 0.5);
      ++outcomes.takeoffs_complete;
    }
    EXPECT_FALSE(armed_on_ground && test::has_command(out, FlightCommand::kHandBack));
    if (engaged && !out.engaged && armed_on_ground && !takeoff) {
      // A landing that ends armed on the ground: only in the land mode, said critically.
      EXPECT_TRUE(test::has_command(out, FlightCommand::kLandMode) || in.fc.land_mode);
      bool critical = in.fc.land_mode;  // the FC took it: it lands and disarms by itself
      for (const FlightEvent& e : out.events)
        critical = critical || e.severity <= kSeverityCritical;
      EXPECT_TRUE(critical);
      if (!in.fc.land_mode) ++outcomes.landings_left_in_land_mode;
    }
    if (engaged && !out.engaged && !takeoff && test::has_event(out, "landed and disarmed"))
      ++outcomes.landings_disarmed;
    if (out.state == FlightState::kAbort && out.changed) ++outcomes.aborts;
    engaged = engaged || out.engaged;
    w.apply(out);
    fc.react(w, out);
    if (engaged && !out.engaged) break;
  }
}

TEST(OutcomeProperty, NeverDoneOverADisarmedVehicleNorArmedOnTheGroundOnEitherStack) {
  for (FcStack stack : {FcStack::kPx4, FcStack::kArduPilot}) {
    Outcomes o;
    for (unsigned seed = 1; seed <= 60; ++seed) {
      SCOPED_TRACE((stack == FcStack::kPx4 ? "px4 seed " : "ardupilot seed ") +
                   std::to_string(seed));
      fly(stack, seed, true, o);
      fly(stack, 1000 + seed, false, o);
    }
    // Both outcomes happen (the property is not vacuous), and so do aborts.
    EXPECT_GT(o.takeoffs_complete, 5);
    EXPECT_GT(o.landings_disarmed, 5);
    EXPECT_GT(o.aborts, 5);
    std::printf(
        "%s: %d take-offs complete, %d landings disarmed, %d left in land mode, %d "
        "aborts\n",
        stack == FcStack::kPx4 ? "px4" : "ardupilot", o.takeoffs_complete, o.landings_disarmed,
        o.landings_left_in_land_mode, o.aborts);
  }
}

}  // namespace
}  // namespace vtol
