<?xml version="1.0" encoding="UTF-8"?>
<!-- The closed-loop simulator: `vtolpilot sim --config config/sim.xml --scenario S --runs N`.
     Every device is the simulator's (type="sim"); every algorithm parameter is the daemon's
     default, as on the aircraft. <sim> sets the world; --scenario presets go over it. -->
<vtolpilot>
  <camera type="sim" width="640" height="480" rate="30Hz">
    <lens model="equidistant" k="203px/rad" cx="320px" cy="240px" fov="175deg"/>
  </camera>
  <adc type="sim" channel_mask="0x0F" rate="20Hz"/>
  <serial type="sim"/>
  <status_light type="memory"/>
  <record frames="png" encoders="2"/>
  <sim scenario="landing" start_height="5m" max_start_offset="2m">
    <fc flavour="px4"/>
  </sim>
</vtolpilot>
