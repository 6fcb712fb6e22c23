<?xml version="1.0"?>
<!-- The whole stack on a shipped scenario, in simulation: trajectory and obstacle publishers, tracker, a kinematic
     robot simulator (setpoint -> measured configuration), kinematics (tf, body markers), distances (clearances,
     witness lines), optional rviz and optional rosbag record of every topic needed for replay.
     roslaunch continuum_avoidance sim.launch scenario:=sim2a_multiple_obstacles rviz:=true record:=false -->
<launch>
  <arg name="scenario" default="sim2a_multiple_obstacles" doc="scenario name: config/scenarios/NAME.yaml"/>
  <arg name="rviz" default="true" doc="start rviz with rviz/continuum.rviz"/>
  <arg name="record" default="false" doc="rosbag record of every topic replay.launch needs"/>
  <arg name="bag" default="$(optenv ROS_HOME /tmp)/continuum_$(arg scenario).bag" doc="bag file of record:=true"/>
  <arg name="metrics" default="false" doc="print a metrics table and write a CSV when the trajectory is done, then stop"/>
  <arg name="metrics_csv" default="$(optenv ROS_HOME /tmp)/continuum_$(arg scenario).csv" doc="CSV of metrics:=true"/>
  <arg name="plot" default="" doc="with metrics:=true: PNG written by scripts/plot_run.py (empty: no plot)"/>
  <arg name="world_frame" default="world"/>
  <arg name="robot_file" default="$(find continuum_avoidance)/config/robot.yaml" doc="robot for the URDF"/>
  <arg name="tracker_config" default="$(find continuum_avoidance)/config/tracker_node.yaml"/>
  <arg name="tracker_rate" default="100" doc="Hz, tracker control rate"/>
  <arg name="sim_rate" default="$(arg tracker_rate)" doc="Hz, rate of the measured configuration"/>
  <arg name="lag" default="0.0" doc="s, first-order lag of the simulated robot"/>
  <arg name="target_rate" default="0" doc="Hz, target rate (0: the scenario's 1/dt)"/>
  <arg name="loop" default="false" doc="loop the trajectory"/>
  <arg name="laps" default="1" doc="laps before the trajectory is done"/>
  <arg name="interactive" default="$(arg rviz)" doc="interactive markers to drag obstacles"/>
  <arg name="rviz_config" default="$(find continuum_avoidance)/rviz/continuum.rviz"/>
  <arg name="scenario_file" value="$(find continuum_avoidance)/config/scenarios/$(arg scenario).yaml"/>

  <param name="robot_description" command="rosrun continuum_avoidance cr_cli urdf --robot $(arg robot_file)"/>

  <node pkg="continuum_avoidance" type="trajectory_publisher" name="trajectory_publisher" output="screen">
    <rosparam command="load" file="$(find continuum_avoidance)/config/trajectory_publisher.yaml"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="rate" value="$(arg target_rate)" type="double"/>
    <param name="loop" value="$(arg loop)"/>
    <param name="laps" value="$(arg laps)" type="int"/>
  </node>

  <node pkg="continuum_avoidance" type="obstacle_publisher" name="obstacle_publisher" output="screen">
    <rosparam command="load" file="$(find continuum_avoidance)/config/obstacle_publisher.yaml"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="interactive" value="$(arg interactive)"/>
  </node>

  <node pkg="continuum_avoidance" type="tracker_node" name="tracker_node" output="screen">
    <rosparam command="load" file="$(arg tracker_config)"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="rate" value="$(arg tracker_rate)" type="double"/>
  </node>

  <node pkg="continuum_avoidance" type="robot_sim_node" name="robot_sim_node" output="screen">
    <rosparam command="load" file="$(find continuum_avoidance)/config/robot_sim_node.yaml"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="rate" value="$(arg sim_rate)" type="double"/>
    <param name="lag_time_constant" value="$(arg lag)" type="double"/>
  </node>

  <include file="$(find continuum_avoidance)/launch/visualisation.launch">
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="rviz_config" value="$(arg rviz_config)"/>
  </include>

  <node if="$(arg record)" pkg="rosbag" type="record" name="recorder"
        args="-O $(arg bag) /measured_configuration /setpoint /target /target_region /obstacles /tracking_status
              /clearances /tf /tf_static /robot_markers /obstacle_markers /trajectory_markers /clearance_markers
              /status_markers"/>

  <node if="$(arg metrics)" pkg="continuum_avoidance" type="sim_metrics.py" name="sim_metrics" output="screen"
        required="true">
    <param name="csv" value="$(arg metrics_csv)"/>
    <param name="plot" value="$(arg plot)"/>
    <param name="scenario" value="$(arg scenario)"/>
  </node>
</launch>
