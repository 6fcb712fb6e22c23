<?xml version="1.0"?>
<!-- The whole stack on a shipped scenario, in simulation: trajectory and obstacle publishers, tracker, a kinematic
     robot simulator (setpoint -> measured configuration), kinematics (tf, body markers), distances (clearances,
     witness lines), optional rviz and optional rosbag record of every topic needed for replay.
     roslaunch continuum_avoidance sim.launch scenario:=sim2a_multiple_obstacles rviz:=true record:=false
     hil:=true replaces the kinematic simulator by hardware in the loop: tracker -> setpoint -> controller_node ->
     motor_command -> motor_driver_node -> serial link on a pty -> robot_sim (the simulated microcontroller:
     motors, tendons, IMUs) -> state frames -> motor_driver_node -> imu_k, motor_states -> controller_node ->
     measured_configuration (from the IMUs) -> tracker.
     roslaunch continuum_avoidance sim.launch hil:=true scenario:=lab_box_circle -->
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
  <arg name="tracker_realtime_priority" default="0" doc="SCHED_FIFO priority of tracker_node (0: normal scheduling)"/>
  <arg name="tracker_cpu_dma_latency" default="-1"
       doc="us, CPU wake-up latency tracker_node requests while it runs (0: idle CPUs poll; -1: no request)"/>
  <arg name="tracker_cpu_affinity" default="-1" doc="CPU tracker_node's threads are pinned to (-1: not pinned)"/>
  <arg name="target_rate" default="0" doc="Hz, target publishing rate (0: the scenario's 1/dt; the path keeps its timing)"/>
  <arg name="loop" default="false" doc="loop the trajectory"/>
  <arg name="laps" default="1" doc="laps before the trajectory is done"/>
  <arg name="interactive" default="$(arg rviz)" doc="interactive markers to drag obstacles"/>
  <arg name="rviz_config" default="$(find continuum_avoidance)/rviz/continuum.rviz"/>
  <arg name="hil" default="false" doc="hardware in the loop: controller_node + motor_driver_node + robot_sim on a pty"/>
  <arg name="pty_link" default="/tmp/continuum_$(anon robot_sim_pty)" doc="hil: symlink to robot_sim's pty"/>
  <arg name="hil_comm_lost_periods" default="50"
       doc="hil: driver/comm_lost_periods; the simulated device is an ordinary process on a shared machine, whose
            scheduling gaps exceed the hardware's 3 periods (6 ms); the hardware keeps 3 (config/motor_driver.yaml)"/>
  <arg name="hil_imu_timeout" default="0.05"
       doc="hil: controller guards/imu_timeout [s]; same reason (the hardware value, 0.006 s, is config/controller.yaml's)"/>
  <arg name="hil_max_dt" default="0.5"
       doc="hil: controller guards/max_dt [s] (hardware 0.05 s); a controller-side scheduling gap is covered by the driver dead-man (zeros after 20 ms)"/>
  <arg name="hil_realtime_priority" default="20"
       doc="hil: SCHED_FIFO priority of robot_sim, motor_driver_node and controller_node (0: off; a warning if refused)"/>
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
    <param name="realtime_priority" value="$(arg tracker_realtime_priority)" type="int"/>
    <param name="cpu_dma_latency" value="$(arg tracker_cpu_dma_latency)" type="int"/>
    <param name="cpu_affinity" value="$(arg tracker_cpu_affinity)" type="int"/>
  </node>

  <node unless="$(arg hil)" pkg="continuum_avoidance" type="robot_sim_node" name="robot_sim_node" output="screen">
    <rosparam command="load" file="$(find continuum_avoidance)/config/robot_sim_node.yaml"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="rate" value="$(arg sim_rate)" type="double"/>
    <param name="lag_time_constant" value="$(arg lag)" type="double"/>
  </node>

  <group if="$(arg hil)">
    <node pkg="continuum_avoidance" type="robot_sim" name="robot_sim" output="screen" required="true">
      <rosparam command="load" file="$(find continuum_avoidance)/config/robot_sim.yaml"/>
      <param name="scenario_file" value="$(arg scenario_file)"/>
      <param name="world_frame" value="$(arg world_frame)"/>
      <param name="link_path" value="$(arg pty_link)"/>
      <param name="realtime_priority" value="$(arg hil_realtime_priority)" type="int"/>
    </node>
    <node pkg="continuum_avoidance" type="motor_driver_node" name="motor_driver_node" output="screen" required="true">
      <rosparam command="load" file="$(find continuum_avoidance)/config/motor_driver_node.yaml"/>
      <rosparam command="load" file="$(find continuum_avoidance)/config/motor_driver.yaml" ns="driver"/>
      <param name="driver/serial/port" value="$(arg pty_link)"/>
      <param name="driver/comm_lost_periods" value="$(arg hil_comm_lost_periods)" type="int"/>
      <param name="auto_enable" value="true"/>
      <param name="realtime_priority" value="$(arg hil_realtime_priority)" type="int"/>
    </node>
    <node pkg="continuum_avoidance" type="controller_node" name="controller_node" output="screen" required="true">
      <rosparam command="load" file="$(find continuum_avoidance)/config/controller_node.yaml"/>
      <rosparam command="load" file="$(find continuum_avoidance)/config/controller.yaml" ns="controller"/>
      <param name="controller/guards/imu_timeout" value="$(arg hil_imu_timeout)" type="double"/>
      <param name="controller/guards/max_dt" value="$(arg hil_max_dt)" type="double"/>
      <param name="scenario_file" value="$(arg scenario_file)"/>
      <param name="world_frame" value="$(arg world_frame)"/>
      <param name="setpoint_period" value="$(eval 1.0 / float(arg('tracker_rate')))" type="double"/>
      <param name="realtime_priority" value="$(arg hil_realtime_priority)" type="int"/>
    </node>
  </group>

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
