<?xml version="1.0"?>
<!-- PLACEHOLDER for the prototype (the controller issue fills in the driver and the attitude controller).
     Wiring: the tendon-motor driver and the IMU controller run on the robot's computer (machine "robot"); the
     tracker, the obstacle and trajectory publishers, the kinematics/distance nodes and rviz on a workstation
     (machine "workstation"), in one ROS graph (ROS_MASTER_URI on one of them; see the ROS multi-machine docs).
     roslaunch continuum_avoidance hardware.launch robot_host:=HOST robot_user:=USER scenario:=NAME -->
<launch>
  <arg name="robot_host" default="localhost" doc="address of the robot's computer (driver, controller)"/>
  <arg name="robot_user" default="$(optenv USER root)" doc="ssh user on the robot's computer"/>
  <arg name="robot_env_loader" default="/opt/continuum_avoidance/env.sh" doc="env-loader script on the robot's computer"/>
  <arg name="workstation_host" default="localhost" doc="address of the workstation (tracker, rviz)"/>
  <arg name="scenario" default="lab_box_circle"/>
  <arg name="rviz" default="true"/>
  <arg name="world_frame" default="world"/>
  <arg name="scenario_file" value="$(find continuum_avoidance)/config/scenarios/$(arg scenario).yaml"/>

  <machine name="robot" address="$(arg robot_host)" user="$(arg robot_user)" env-loader="$(arg robot_env_loader)"
           default="never"/>
  <machine name="workstation" address="$(arg workstation_host)" default="true"/>

  <!-- On the robot's computer (filled in by the controller issue): the motor driver and attitude controller
       subscribe to `setpoint` and publish `measured_configuration`. Until then nothing here drives hardware.
  <node machine="robot" pkg="continuum_avoidance" type="controller_node" name="controller_node" required="true"/>
  -->

  <group>
    <node machine="workstation" pkg="continuum_avoidance" type="trajectory_publisher" name="trajectory_publisher">
      <rosparam command="load" file="$(find continuum_avoidance)/config/trajectory_publisher.yaml"/>
      <param name="scenario_file" value="$(arg scenario_file)"/>
      <param name="world_frame" value="$(arg world_frame)"/>
    </node>
    <node machine="workstation" pkg="continuum_avoidance" type="obstacle_publisher" name="obstacle_publisher">
      <rosparam command="load" file="$(find continuum_avoidance)/config/obstacle_publisher.yaml"/>
      <param name="scenario_file" value="$(arg scenario_file)"/>
      <param name="world_frame" value="$(arg world_frame)"/>
    </node>
    <node machine="workstation" pkg="continuum_avoidance" type="tracker_node" name="tracker_node" output="screen">
      <rosparam command="load" file="$(find continuum_avoidance)/config/tracker_node.yaml"/>
      <param name="scenario_file" value="$(arg scenario_file)"/>
      <param name="world_frame" value="$(arg world_frame)"/>
    </node>
  </group>
  <param name="robot_description" command="rosrun continuum_avoidance cr_cli urdf"/>
  <include file="$(find continuum_avoidance)/launch/visualisation.launch">
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
</launch>
