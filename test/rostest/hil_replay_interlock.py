#!/usr/bin/python3
"""rostest node (hil_replay_interlock.test): under use_sim_time the driver never opens the port, even with
auto_enable: REFUSED, ~enable refused, and the device behind the port receives nothing. Publishes /clock itself
(as rosbag play --clock would)."""
import sys
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from continuum_avoidance.msg import DeviceSimState, MotorDriverState

PKG = "continuum_avoidance"


class ReplayInterlock(unittest.TestCase):
    def test_driver_refuses_to_open_the_port(self):
        rospy.init_node("hil_replay_interlock")
        self.assertTrue(rospy.get_param("/use_sim_time"))
        clock = rospy.Publisher("/clock", Clock, queue_size=10)
        state = {}
        lock = threading.Lock()

        def keep(name):
            def cb(m):
                with lock:
                    state[name] = m
            return cb
        rospy.Subscriber("driver_state", MotorDriverState, keep("driver"), queue_size=10)
        rospy.Subscriber("robot_sim/state", DeviceSimState, keep("device"), queue_size=10)
        t0 = time.time()
        while time.time() - t0 < 4.0:  # a replayed clock from 1000 s on
            clock.publish(Clock(clock=rospy.Time.from_sec(1000.0 + time.time() - t0)))
            time.sleep(0.01)
        with lock:
            self.assertIn("driver", state, "no driver_state (the node must stay up and say REFUSED)")
            self.assertIn("device", state, "no robot_sim/state")
            d, dev = state["driver"], state["device"]
        self.assertEqual(d.state, MotorDriverState.REFUSED, "%s (%s)" % (d.state_name, d.reason))
        self.assertIn("use_sim_time", d.reason)
        self.assertEqual(dev.bytes_received, 0, "the driver wrote to the port")
        self.assertEqual(dev.frames_received, 0)
        self.assertFalse(dev.enabled)
        rospy.wait_for_service("motor_driver_node/enable", 5.0)
        r = rospy.ServiceProxy("motor_driver_node/enable", Trigger)()
        self.assertFalse(r.success)
        self.assertIn("use_sim_time", r.message)
        print("replay interlock: %s (%s); device bytes received %d; enable: %s" % (d.state_name, d.reason,
                                                                                   dev.bytes_received, r.message))


if __name__ == "__main__":
    rostest.rosrun(PKG, "hil_replay_interlock", ReplayInterlock, sys.argv)
