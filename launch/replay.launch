<?xml version="1.0"?>
<!-- Replays a bag recorded by sim.launch record:=true (or on the robot): plays it with clock, under use_sim_time,
     regenerates the frames, markers and clearances from the recorded measured configurations and obstacles, and
     opens rviz. It never starts a hardware driver or the tracker: replay cannot move the robot.
     The recorded outputs are remapped to *_recorded (tf -> /tf_recorded, clearances -> /clearances_recorded, ...)
     so that the regenerated ones can be compared with them.
     roslaunch continuum_avoidance replay.launch bag:=FILE [loop:=true] [rviz:=true] -->
<launch>
  <arg name="bag" doc="bag file to replay"/>
  <arg name="rviz" default="true"/>
  <arg name="loop" default="false" doc="rosbag play --loop (backward time jumps reset the nodes)"/>
  <arg name="rate" default="1.0" doc="playback rate factor"/>
  <arg name="start_delay" default="1.0" doc="s, rosbag play --delay, so that the nodes are up before the first message"/>
  <arg name="world_frame" default="world"/>
  <arg name="scenario" default="" doc="the scenario the bag was recorded with (its robot_base places the robot); empty: robot_file's base"/>
  <arg name="robot_file" default="$(find continuum_avoidance)/config/robot.yaml"/>
  <arg name="rviz_config" default="$(find continuum_avoidance)/rviz/continuum.rviz"/>
  <arg name="loop_flag" value="--loop" if="$(arg loop)"/>
  <arg name="loop_flag" value="" unless="$(arg loop)"/>
  <arg name="scenario_file" value="$(find continuum_avoidance)/config/scenarios/$(arg scenario).yaml" if="$(eval scenario != '')"/>
  <arg name="scenario_file" value="" if="$(eval scenario == '')"/>

  <param name="use_sim_time" value="true"/>
  <param name="robot_description" command="rosrun continuum_avoidance cr_cli urdf --robot $(arg robot_file)"/>

  <node pkg="rosbag" type="play" name="player" output="screen"
        args="--clock --delay=$(arg start_delay) --rate=$(arg rate) $(arg loop_flag) $(arg bag)
              /tf:=/tf_recorded /clearances:=/clearances_recorded /robot_markers:=/robot_markers_recorded
              /clearance_markers:=/clearance_markers_recorded"/>

  <include file="$(find continuum_avoidance)/launch/visualisation.launch">
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="robot_file" value="$(arg robot_file)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="rviz_config" value="$(arg rviz_config)"/>
  </include>
</launch>
