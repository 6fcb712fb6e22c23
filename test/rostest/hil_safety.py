#!/usr/bin/python3
"""rostest node (hil_safety.test): e-stop and NaN setpoint through the ROS graph of the HIL nodes. The device's own
view (robot_sim/state: motor targets, non-zero commands received) is the witness that nothing moves.

Bounds: a safe state within 0.25 s of the request (the ROS graph and this Python node add latency; the 3-period
bound is checked by the core's lock-stepped test_hil_pty), and no motion command reaching the device afterwards.
"""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from std_srvs.srv import Trigger

from continuum_avoidance.msg import Configuration, ControllerState, DeviceSimState, MotorDriverState

PKG = "continuum_avoidance"
Q0 = [0.3, 0.0, 0.3, 0.0, 0.3, 0.0]  # lab_box_circle's initial configuration


class Graph:
    def __init__(self):
        self.lock = threading.Lock()
        self.driver = self.controller = self.device = None
        self.nan = False
        rospy.Subscriber("driver_state", MotorDriverState, self.set("driver"), queue_size=10)
        rospy.Subscriber("controller_state", ControllerState, self.set("controller"), queue_size=10)
        rospy.Subscriber("robot_sim/state", DeviceSimState, self.set("device"), queue_size=10)
        self.pub = rospy.Publisher("setpoint", Configuration, queue_size=10)
        self.t0 = time.time()
        threading.Thread(target=self.publish, daemon=True).start()

    def set(self, name):
        def cb(m):
            with self.lock:
                setattr(self, name, m)
        return cb

    def publish(self):
        """A moving setpoint at 100 Hz (theta of every segment oscillating by 0.1 rad at 0.5 Hz)."""
        while not rospy.is_shutdown():
            s = 0.1 * math.sin(math.pi * (time.time() - self.t0))
            m = Configuration()
            m.header.stamp = rospy.Time.now()
            m.theta = [Q0[0] + s, Q0[2] + s, Q0[4] + s]
            m.phi = [0.2, 0.0, -0.2]
            with self.lock:
                if self.nan:
                    m.theta[1] = float("nan")
                    self.nan = False
            self.pub.publish(m)
            time.sleep(0.01)

    def get(self, name):
        with self.lock:
            return getattr(self, name)

    def wait(self, pred, timeout, what):
        end = time.time() + timeout
        while time.time() < end:
            if pred():
                return time.time()
            time.sleep(0.005)
        raise AssertionError("timeout (%.2f s) waiting for %s; driver %s (%s), controller %s" % (
            timeout, what, getattr(self.get("driver"), "state_name", None), getattr(self.get("driver"), "reason", None),
            getattr(self.get("controller"), "status_name", None)))


def call(name):
    rospy.wait_for_service(name, 10.0)
    return rospy.ServiceProxy(name, Trigger)()


class HilSafety(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("hil_safety")
        cls.g = Graph()
        cls.g.wait(lambda: cls.g.get("driver") is not None and cls.g.get("driver").state == MotorDriverState.HOLD,
                   15.0, "driver HOLD")
        cls.g.wait(lambda: cls.g.get("device") is not None, 5.0, "robot_sim/state")

    def enableAndMove(self):
        g = self.g
        r = call("motor_driver_node/enable")
        self.assertTrue(r.success, r.message)
        g.wait(lambda: g.get("driver").state == MotorDriverState.ENABLED, 1.0, "driver ENABLED")
        g.wait(lambda: g.get("controller") is not None and g.get("controller").status == ControllerState.OK, 2.0,
               "controller OK")
        n0 = g.get("device").nonzero_commands
        g.wait(lambda: g.get("device").nonzero_commands > n0 + 50, 3.0, "motion commands on the device")
        g.wait(lambda: max(abs(v) for v in g.get("device").motor_speeds) > 0.05, 3.0, "motors turning")

    def expectNoMotion(self, seconds, state):
        g = self.g
        n = g.get("device").nonzero_commands
        end = time.time() + seconds
        while time.time() < end:
            d = g.get("driver")
            self.assertEqual(d.state, state, "driver left %d: %s (%s)" % (state, d.state_name, d.reason))
            time.sleep(0.02)
        dev = g.get("device")
        self.assertEqual(dev.nonzero_commands, n, "the device received motion commands")
        self.assertEqual(max(abs(v) for v in dev.motor_targets), 0.0)
        self.assertFalse(dev.enabled)

    def test_1_estop_latches_and_reset_does_not_resume(self):
        g = self.g
        self.enableAndMove()
        t = time.time()
        r = call("motor_driver_node/estop")
        self.assertTrue(r.success, r.message)
        t_safe = g.wait(lambda: g.get("device").estop_latched and
                        max(abs(v) for v in g.get("device").motor_targets) == 0.0, 1.0, "device e-stopped")
        print("e-stop: device latched and targets zero %.3f s after the service call" % (t_safe - t))
        self.assertLess(t_safe - t, 0.25)
        self.assertEqual(g.get("driver").state, MotorDriverState.ESTOP)
        self.expectNoMotion(0.5, MotorDriverState.ESTOP)
        self.assertFalse(call("motor_driver_node/enable").success, "enable must not leave ESTOP")
        r = call("motor_driver_node/reset")
        self.assertTrue(r.success, r.message)
        g.wait(lambda: g.get("driver").state == MotorDriverState.HOLD, 1.0, "HOLD after reset")
        g.wait(lambda: not g.get("device").estop_latched, 1.0, "device e-stop cleared")
        self.expectNoMotion(1.0, MotorDriverState.HOLD)  # setpoints keep coming: reset alone does not resume
        self.enableAndMove()  # an explicit enable does

    def test_2_nan_setpoint_stops_the_motors(self):
        g = self.g
        time.sleep(0.2)  # the latest driver_state
        if g.get("driver").state != MotorDriverState.ENABLED:
            self.enableAndMove()
        t = time.time()
        with g.lock:
            g.nan = True  # one NaN setpoint; good ones follow
        g.wait(lambda: g.get("controller").latched, 1.0, "controller latched")
        t_safe = g.wait(lambda: not g.get("device").enabled and
                        max(abs(v) for v in g.get("device").motor_targets) == 0.0, 1.0, "motors stopped")
        print("NaN setpoint: device disabled, targets zero %.3f s after the NaN was queued" % (t_safe - t))
        self.assertLess(t_safe - t, 0.25)
        self.assertEqual(g.get("controller").latched_cause, "SETPOINT_INVALID")
        self.assertEqual(g.get("driver").state, MotorDriverState.HOLD)
        self.assertIn("controller_latched", g.get("driver").reason)
        self.assertGreaterEqual(g.get("controller").setpoints_rejected, 1)
        self.expectNoMotion(1.0, MotorDriverState.HOLD)  # good setpoints alone do not resume
        self.enableAndMove()
        self.assertFalse(g.get("controller").latched)


if __name__ == "__main__":
    rostest.rosrun(PKG, "hil_safety", HilSafety, sys.argv)
