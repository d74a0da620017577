<?xml version="1.0" encoding="UTF-8"?>
<!-- config/pandaboard.xml with the flight controller replaced by PX4 SITL on this machine:
     its offboard/API link of instance 0 (PX4 listens on udp 14580 and sends to 14540; system
     id 1). Instance N: local_port 14540+N, remote_port 14580+N, fc_system_id N+1. The camera,
     ADC and light are still the board's; on a desktop swap in the fakes of replay.xml. -->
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
  <serial type="udp" local_address="0.0.0.0" local_port="14540" remote_address="127.0.0.1"
          remote_port="14580"/>
  <mavlink system_id="1" component_id="191" fc_system_id="1" fc_component_id="1" heartbeat_rate="1Hz"
           link_timeout="3s"/>
  <status_light type="sysfs" path="/sys/class/leds/pandaboard::status1/brightness" max_brightness="1"/>
  <loop clock="monotonic" flush_interval="1s"/>
  <supervisor init_timeout="5s" fault_repeat="10s"/>
  <record frames="jpg" jpeg_quality="90"/>
</vtolpilot>
