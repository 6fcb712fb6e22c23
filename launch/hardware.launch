<?xml version="1.0"?>
<!-- The stack on the prototype. Wiring: the tendon-motor driver (motor_driver_node) and the IMU attitude
     controller (controller_node) run on the robot's computer (machine "robot"); the tracker, the obstacle and
     trajectory publishers, the kinematics/distance nodes and rviz on a workstation (machine "workstation"), in one
     ROS graph (ROS_MASTER_URI on one of them; see the ROS multi-machine docs).
     Serial: roslaunch continuum_avoidance hardware.launch port:=/dev/ttyUSB0 robot_host:=HOST robot_user:=USER
     CAN:    roslaunch continuum_avoidance hardware.launch can:=can0 ...
     Nothing moves until the driver is enabled: rosservice call /motor_driver_node/enable. E-stop:
     rosservice call /motor_driver_node/estop (latched; /motor_driver_node/reset then enable to resume).
     Never with use_sim_time (the driver refuses to open the port). -->
<launch>
  <arg name="robot_host" default="localhost" doc="address of the robot's computer (driver, controller)"/>
  <arg name="robot_user" default="$(optenv USER root)" doc="ssh user on the robot's computer"/>
  <arg name="robot_env_loader" default="/opt/continuum_avoidance/env.sh" doc="env-loader script on the robot's computer"/>
  <arg name="workstation_host" default="localhost" doc="address of the workstation (tracker, rviz)"/>
  <arg name="port" default="/dev/ttyUSB0" doc="serial port of the motor/IMU microcontroller (transport serial)"/>
  <arg name="can" default="" doc="SocketCAN interface (e.g. can0); non-empty selects the CAN transport"/>
  <arg name="driver_config" default="$(find continuum_avoidance)/config/motor_driver.yaml"/>
  <arg name="controller_config" default="$(find continuum_avoidance)/config/controller.yaml"/>
  <arg name="tracker_rate" default="100" doc="Hz, tracker control rate (the controller ramps each setpoint over 1/rate)"/>
  <arg name="scenario" default="lab_box_circle"/>
  <arg name="rviz" default="true"/>
  <arg name="world_frame" default="world"/>
  <arg name="scenario_file" value="$(find continuum_avoidance)/config/scenarios/$(arg scenario).yaml"/>

  <machine name="robot" address="$(arg robot_host)" user="$(arg robot_user)" env-loader="$(arg robot_env_loader)"
           default="never"/>
  <machine name="workstation" address="$(arg workstation_host)" default="true"/>

  <!-- On the robot's computer: the motor driver (link, safety) and the attitude controller (setpoint + IMUs ->
       motor commands; publishes measured_configuration from the IMUs for the tracker). -->
  <node machine="robot" pkg="continuum_avoidance" type="motor_driver_node" name="motor_driver_node" output="screen"
        required="true">
    <rosparam command="load" file="$(find continuum_avoidance)/config/motor_driver_node.yaml"/>
    <rosparam command="load" file="$(arg driver_config)" ns="driver"/>
    <param name="driver/transport" value="$(eval 'can' if arg('can') else 'serial')"/>
    <param name="driver/serial/port" value="$(arg port)"/>
    <param if="$(eval arg('can') != '')" name="driver/can/interface" value="$(arg can)"/>
    <param name="auto_enable" value="false"/>
  </node>
  <node machine="robot" pkg="continuum_avoidance" type="controller_node" name="controller_node" output="screen"
        required="true">
    <rosparam command="load" file="$(find continuum_avoidance)/config/controller_node.yaml"/>
    <rosparam command="load" file="$(arg controller_config)" ns="controller"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="setpoint_period" value="$(eval 1.0 / float(arg('tracker_rate')))" type="double"/>
  </node>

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
      <param name="rate" value="$(arg tracker_rate)" type="double"/>
    </node>
  </group>
  <param name="robot_description" command="rosrun continuum_avoidance cr_cli urdf"/>
  <include file="$(find continuum_avoidance)/launch/visualisation.launch">
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
</launch>
