<?xml version="1.0" encoding="UTF-8"?>
<!-- The source design's hardware: Pandaboard (OMAP4, dual Cortex-A9), USB fisheye camera,
     four MB1210 sonars on an AD7997 over I2C, flight controller on the expansion UART. -->
<vtolpilot>
  <camera type="v4l2" device="/dev/video0" width="640" height="480" rate="30Hz" fourcc="MJPG"
          timeout="500ms">
    <!-- Equidistant fisheye r = k·θ, ≈175° field of view. -->
    <lens model="equidistant" k="203px/rad" cx="320px" cy="240px" fov="175deg"/>
    <mount roll="0deg" pitch="0deg" yaw="0deg" x="0m" y="0m" z="0.05m"/>
  </camera>
  <!-- AD7997-0 with AS pin low; sonars on VIN1..VIN4 (channels 0..3), Vcc-referenced. -->
  <adc type="ad7997" bus="/dev/i2c-4" address="0x23" channel_mask="0x0F" rate="20Hz" timeout="500ms"/>
  <sonars min_range="20cm" max_range="700cm" per_count="1cm">
    <sonar name="front_right" channel="0" x="0.20m" y="0.20m" z="0.25m"/>
    <sonar name="rear_right" channel="1" x="-0.20m" y="0.20m" z="0.25m"/>
    <sonar name="rear_left" channel="2" x="-0.20m" y="-0.20m" z="0.25m"/>
    <sonar name="front_left" channel="3" x="0.20m" y="-0.20m" z="0.25m"/>
  </sonars>
  <serial type="serial" device="/dev/ttyO2" baud="921600"/>
  <mavlink system_id="1" component_id="191" fc_system_id="1" fc_component_id="1" heartbeat_rate="1Hz"
           link_timeout="3s"/>
  <status_light type="sysfs" path="/sys/class/leds/pandaboard::status1/brightness" max_brightness="1"/>
  <loop clock="monotonic" flush_interval="1s"/>
  <supervisor init_timeout="5s" fault_repeat="10s"/>
  <record frames="jpg" jpeg_quality="90"/>
</vtolpilot>
