<?xml version="1.0" encoding="UTF-8"?>
<!-- The closed-loop simulator: `vtolpilot sim --config config/sim.xml --scenario S --runs N`.
     Every device is the simulator's (type="sim"); every algorithm parameter is the daemon's
     default, as on the aircraft. <sim> sets the world; --scenario presets go over it. -->
<!-- config/sim.xml with the FC model's estimator noise of PX4 SITL (SIH): the model
     side of tools/px4-campaign.sh. -->
<vtolpilot>
  <camera type="sim" width="640" height="480" rate="30Hz">
    <lens model="equidistant" k="203px/rad" cx="320px" cy="240px" fov="175deg"/>
  </camera>
  <adc type="sim" channel_mask="0x0F" rate="20Hz"/>
  <serial type="sim"/>
  <status_light type="memory"/>
  <record frames="png"/>
  <sim scenario="landing" start_height="5m" max_start_offset="2m">
    <!-- The FC model's estimator as PX4 SITL's (SIH) was measured against its ground truth
         (issue 18): LOCAL_POSITION_NED − truth 0.07 / 0.16 m rms north / east, correlated over
         about 2 s (0.62 at 2 s, ~0 at 5 s), seed 3 of the PX4 campaign. -->
    <fc flavour="px4" position_noise="0.12m" noise_correlation="2s"/>
  </sim>
</vtolpilot>
