<vtolpilot>
    <camera type="images" device="/dev/video0" width="640" height="480" rate="10Hz" fourcc="MJPG" path="/work/main/build/synth/frames" timestamps="" timeout="1s" max_consecutive_failures="5">
        <lens model="equidistant" k="203px/rad" cx="320px" cy="240px" fx="203px" fy="203px" k1="0" k2="0" k3="0" k4="0" fov="175deg"/>
        <mount roll="0deg" pitch="0deg" yaw="0deg" x="0m" y="0m" z="0m"/>
    </camera>
    <adc type="csv" bus="/dev/i2c-1" address="35" channel_mask="15" rate="20Hz" path="/work/main/build/synth/adc.csv" timeout="500ms" max_consecutive_failures="5"/>
    <sonars min_range="0.2m" max_range="7m" per_count="0.01m">
        <filter stuck_time="1s" stuck_variation="0.03m" stuck_timeout="10s" max_vertical_speed="3m/s" spike_margin="0.15m" spike_confirm="3" stale_timeout="300ms"/>
        <fusion leg_sigma="0.02m" unmodelled_slope="5deg" max_tilt="30deg"/>
        <sonar name="front_right" channel="0" x="0.2m" y="0.2m" z="0.25m"/>
        <sonar name="rear_right" channel="1" x="-0.2m" y="0.2m" z="0.25m"/>
        <sonar name="rear_left" channel="2" x="-0.2m" y="-0.2m" z="0.25m"/>
        <sonar name="front_left" channel="3" x="0.2m" y="-0.2m" z="0.25m"/>
    </sonars>
    <height_filter rate_walk="0.5m/s" fc_bias_walk="0.05m" fc_altitude_sigma="0.1m" inverse_tau_sigma="0.05Hz" min_tau_height="0.4m" gate="4" reset_after="5" max_delay="200ms" sonar_timeout="500ms" max_height_sigma="0.25m" initial_rate_sigma="1m/s"/>
    <serial type="tlog" device="/dev/ttyO2" baud="57600" path="/work/main/build/synth/fc.tlog" replay_system_id="1" replay_component_id="1" epoch_offset="1767225500s" timeout="3s" max_consecutive_failures="5"/>
    <mavlink system_id="1" component_id="191" fc_system_id="1" fc_component_id="1" heartbeat_rate="1Hz" link_timeout="3s" history_span="2s" history_max_hold="60ms" assumed_latency="0s" landing_target="px4" distance_sensor="true" setpoints="true" commands="true">
        <timesync interval="1s" max_rtt="50ms" rtt_outlier_factor="3" window="15" min_samples="3" reset_jump="10ms" reset_after="3" max_age="10s"/>
    </mavlink>
    <status_light type="memory" path="" active_low="false" max_brightness="1"/>
    <loop clock="replay" adc_margin="2ms" flush_interval="1s"/>
    <supervisor init_timeout="5s" fault_repeat="10s"/>
    <record frames="jpg" jpeg_quality="85"/>
    <detector hsv="indoor" pad_radius="0.75m" roi_radius="235px" min_height="0.5m" max_height="10m" height_tolerance="0.3" morph_kernel="5" min_fill="0.8" max_fit_residual="0.06" min_confidence="0.5" track_window="2.5" max_jump="60px" jump_confirm="3" track_timeout="500ms">
        <hsv_profile name="indoor" h_low="170" h_high="10" s_low="90" s_high="255" v_low="60" v_high="255"/>
        <hsv_profile name="outdoor" h_low="165" h_high="15" s_low="70" s_high="255" v_low="40" v_high="255"/>
    </detector>
    <flow grid_step="24" max_points="300" min_distance="10" corner_quality="0.01" reseed_fraction="0.7" window="11" pyramid_levels="3" fb_max="0.5px" max_ray_angle="60deg" max_interval="500ms">
        <foe design_cell="24" design_threshold="0.4" design_min_flow="0.5px" design_min_area="3" design_min_solidity="0.6" design_min_circularity="0.3" lsq_min_flow="0.15px" lsq_inlier="0.5px" lsq_min_radius="20px" lsq_iterations="60" lsq_min_inliers="15" lsq_min_inlier_ratio="0.5" divergence_min_vectors="15" divergence_min_radius="10px"/>
    </flow>
</vtolpilot>
