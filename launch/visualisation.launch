<?xml version="1.0"?>
<!-- Frames, markers and clearances from a configuration stream (measured_configuration) and obstacles: shared by
     sim.launch and replay.launch. -->
<launch>
  <arg name="scenario_file" default="" doc="robot (with the scenario's base) from this scenario; empty: robot_file"/>
  <arg name="robot_file" default="$(find continuum_avoidance)/config/robot.yaml"/>
  <arg name="world_frame" default="world"/>
  <arg name="rviz" default="true"/>
  <arg name="rviz_config" default="$(find continuum_avoidance)/rviz/continuum.rviz"/>

  <node pkg="continuum_avoidance" type="kinematics_node" name="kinematics_node" output="screen">
    <rosparam command="load" file="$(find continuum_avoidance)/config/kinematics_node.yaml"/>
    <param name="robot_file" value="$(arg robot_file)"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <remap from="configuration" to="measured_configuration"/>
  </node>

  <node pkg="continuum_avoidance" type="distance_node" name="distance_node" output="screen">
    <rosparam command="load" file="$(find continuum_avoidance)/config/distance_node.yaml"/>
    <param name="robot_file" value="$(arg robot_file)"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <remap from="configuration" to="measured_configuration"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
