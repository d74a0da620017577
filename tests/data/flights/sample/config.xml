<vtolpilot>
    <camera type="images" device="/dev/video0" width="640" height="480" rate="10Hz" fourcc="MJPG" path="/work/main/build/synth/frames" timestamps="" timeout="1s" max_consecutive_failures="5">
        <lens model="equidistant" k="203px/rad" cx="320px" cy="240px" fx="203px" fy="203px" k1="0" k2="0" k3="0" k4="0" fov="175deg"/>
        <mount roll="0deg" pitch="0deg" yaw="0deg" x="0m" y="0m" z="0m"/>
    </camera>
    <adc type="csv" bus="/dev/i2c-1" address="35" channel_mask="15" rate="20Hz" path="/work/main/build/synth/adc.csv" timeout="500ms" max_consecutive_failures="5"/>
    <sonars min_range="0.2m" max_range="7m" per_count="0.01m">
        <sonar name="front_right" channel="0" x="0.2m" y="0.2m" z="0.25m"/>
        <sonar name="rear_right" channel="1" x="-0.2m" y="0.2m" z="0.25m"/>
        <sonar name="rear_left" channel="2" x="-0.2m" y="-0.2m" z="0.25m"/>
        <sonar name="front_left" channel="3" x="0.2m" y="-0.2m" z="0.25m"/>
    </sonars>
    <serial type="tlog" device="/dev/ttyO2" baud="57600" path="/work/main/build/synth/fc.tlog" replay_system_id="1" epoch_offset="1767225500s" timeout="3s" max_consecutive_failures="5"/>
    <mavlink system_id="1" component_id="191" fc_system_id="1" fc_component_id="1" heartbeat_rate="1Hz" link_timeout="3s"/>
    <status_light type="memory" path="" active_low="false" max_brightness="1"/>
    <loop clock="replay" adc_margin="2ms" flush_interval="1s"/>
    <supervisor init_timeout="5s" fault_repeat="10s"/>
    <record frames="jpg" jpeg_quality="85"/>
</vtolpilot>
