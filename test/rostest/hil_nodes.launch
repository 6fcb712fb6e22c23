<?xml version="1.0"?>
<!-- The hardware-in-the-loop nodes alone (no tracker): robot_sim on a pty, motor_driver_node, controller_node. For
     the HIL safety rostests, which publish the setpoints themselves. -->
<launch>
  <arg name="scenario" default="lab_box_circle"/>
  <arg name="auto_enable" default="false"/>
  <arg name="with_driver" default="true" doc="false: the test starts motor_driver_node itself"/>
  <arg name="pty_link" default="/tmp/continuum_$(anon hil_pty)"/>
  <arg name="scenario_file" value="$(find continuum_avoidance)/config/scenarios/$(arg scenario).yaml"/>
  <node pkg="continuum_avoidance" type="robot_sim" name="robot_sim" output="screen" required="true">
    <rosparam command="load" file="$(find continuum_avoidance)/config/robot_sim.yaml"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="world"/>
    <param name="link_path" value="$(arg pty_link)"/>
    <param name="realtime_priority" value="20" type="int"/>
  </node>
  <node if="$(arg with_driver)" pkg="continuum_avoidance" type="motor_driver_node" name="motor_driver_node" output="screen">
    <rosparam command="load" file="$(find continuum_avoidance)/config/motor_driver_node.yaml"/>
    <rosparam command="load" file="$(find continuum_avoidance)/config/motor_driver.yaml" ns="driver"/>
    <param name="driver/serial/port" value="$(arg pty_link)"/>
    <param name="driver/comm_lost_periods" value="50" type="int"/>
    <param name="auto_enable" value="$(arg auto_enable)"/>
    <param name="realtime_priority" value="20" type="int"/>
  </node>
  <node pkg="continuum_avoidance" type="controller_node" name="controller_node" output="screen">
    <rosparam command="load" file="$(find continuum_avoidance)/config/controller_node.yaml"/>
    <rosparam command="load" file="$(find continuum_avoidance)/config/controller.yaml" ns="controller"/>
    <param name="controller/guards/imu_timeout" value="0.05" type="double"/>
    <param name="controller/guards/max_dt" value="0.1" type="double"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="world"/>
    <param name="realtime_priority" value="20" type="int"/>
  </node>
</launch>
