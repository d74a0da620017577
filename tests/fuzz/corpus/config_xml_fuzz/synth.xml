<?xml version="1.0" encoding="UTF-8"?>
<!-- Synthetic sensors: the loop over the streams tools/synth-flight renders into build/synth
     (a scripted descent over the pad), on replayed time. tools/make-sample-flight.sh records
     tests/data/flights/sample with it. The closed-loop simulator replaces these fakes. -->
<vtolpilot>
  <camera type="images" path="../build/synth/frames" width="640" height="480" rate="10Hz">
    <lens model="equidistant" k="203px/rad" cx="320px" cy="240px" fov="175deg"/>
  </camera>
  <adc type="csv" path="../build/synth/adc.csv" channel_mask="0x0F" rate="20Hz"/>
  <serial type="tlog" path="../build/synth/fc.tlog" replay_system_id="1" epoch_offset="1767225500s"/>
  <status_light type="memory"/>
  <loop clock="replay"/>
  <record frames="jpg" jpeg_quality="85"/>
</vtolpilot>
