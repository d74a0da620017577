<?xml version="1.0" encoding="UTF-8"?>
<!-- Fake devices over the sample flight kept in the repository (tests/data/flights/sample),
     on replayed time: works from a fresh clone, no hardware. -->
<vtolpilot>
  <camera type="images" path="../tests/data/flights/sample/frames" width="640" height="480" rate="10Hz">
    <lens model="equidistant" k="203px/rad" cx="320px" cy="240px" fov="175deg"/>
  </camera>
  <adc type="csv" path="../tests/data/flights/sample/adc.csv" channel_mask="0x0F" rate="20Hz"/>
  <serial type="tlog" path="../tests/data/flights/sample/flight.tlog" replay_system_id="1"
          epoch_offset="1767225500s"/>
  <status_light type="memory"/>
  <loop clock="replay"/>
  <!-- Lossless frames, so that a replay of a recording made with this file sees the same
       pixels and decides exactly the same (the default JPEG is cheaper on the board). -->
  <record frames="png"/>
</vtolpilot>
