#!/usr/bin/python3
"""rostest node (test/rostest/hil_lab_box_circle.test): the hardware-in-the-loop stack (sim.launch hil:=true) on a
scenario. Checks, from the device's TRUE configuration (robot_sim/true_configuration, never seen by the host side)
with the independent checker of ca_check.py:
  - the true body keeps the safety margin at every sample;
  - the true tip's RMS error to the targets, after `settle` seconds, is at most `rms_bound`: each TrackingStatus
    (step time s, target x) is compared with the true tip at s + 1/rate (when its setpoint is due), interpolated
    between true samples;
  - the driver stayed ENABLED (no COMM_LOST, no fault) and the controller never latched.
Private parameters: scenario, settle [s], rms_bound [m], timeout [s].
"""
import bisect
import math
import os
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
from std_msgs.msg import Bool

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ca_check  # noqa: E402
from graph_util import wait_done  # noqa: E402
from continuum_avoidance.msg import (Configuration, ControllerState, MotorDriverState,  # noqa: E402
                                     ObstacleArray, TrackingStatus)

PKG = "continuum_avoidance"


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.true, self.status, self.obstacles, self.driver, self.controller = [], [], [], [], []
        self.done = False
        # The true configuration is recorded past the end (queued samples of the lap's last steps still count).
        rospy.Subscriber("robot_sim/true_configuration", Configuration, self.add(self.true, always=True),
                         queue_size=2000, tcp_nodelay=True)
        rospy.Subscriber("tracking_status", TrackingStatus, self.add(self.status), queue_size=2000, tcp_nodelay=True)
        rospy.Subscriber("obstacles", ObstacleArray, self.add(self.obstacles), queue_size=100)
        rospy.Subscriber("driver_state", MotorDriverState, self.add(self.driver), queue_size=2000)
        rospy.Subscriber("controller_state", ControllerState, self.on_controller, queue_size=5000)
        rospy.Subscriber("trajectory_publisher/done", Bool, self.on_done, queue_size=1)
        self.latched = []
        self.last_controller = None

    def add(self, lst, always=False):
        def cb(m):
            with self.lock:
                if always or not self.done:
                    lst.append(m)
        return cb

    def on_controller(self, m):
        with self.lock:
            if self.done:
                return  # the lap is the measured window
            self.last_controller = m
            if m.latched:
                self.latched.append(m)

    def on_done(self, m):
        if m.data:
            with self.lock:
                self.done = True


class HilTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_hil")
        cls.name = rospy.get_param("~scenario")
        cls.settle = float(rospy.get_param("~settle", 1.0))
        cls.rms_bound = float(rospy.get_param("~rms_bound", 0.005))
        timeout = float(rospy.get_param("~timeout", 120.0))
        cls.scenario_file = ca_check.scenario_path(cls.name)
        cls.rec = Recorder()
        wait_done(cls.rec, timeout)
        rospy.sleep(1.0)  # the true samples of the last steps
        with cls.rec.lock:
            cls.true = list(cls.rec.true)
            cls.steps = [s for s in cls.rec.status if s.steps > 0]
            cls.obstacles = list(cls.rec.obstacles)
            cls.driver = list(cls.rec.driver)
            cls.latched = list(cls.rec.latched)
        sc, cls.robot = ca_check.load_scenario(cls.scenario_file)
        cls.margin = float(sc["safety_margin"])
        cls.dt = 1.0 / float(rospy.get_param("/tracker_node/rate"))

    def test_0_completed(self):
        self.assertTrue(self.rec.done, "the trajectory publisher never reported done")
        self.assertGreater(len(self.true), 100, "too few true_configuration samples")
        self.assertGreater(len(self.steps), 500, "too few tracker steps")

    def test_1_true_body_keeps_the_margin(self):
        self.assertTrue(self.obstacles and self.obstacles[-1].obstacles, "no obstacles received")
        obs = self.obstacles[-1]  # the lab's box is static
        worst = (float("inf"), None, None)
        for m in self.true:
            d, name = ca_check.min_clearance(self.robot, m.theta, m.phi, obs.obstacles,
                                             (m.header.stamp - obs.header.stamp).to_sec(), ds=0.002, rim=32)
            if d < worst[0]:
                worst = (d, name, m.header.stamp.to_sec())
        print("[%s] HIL: %d true configurations checked, min sampled clearance %.2f mm (%s)" %
              (self.name, len(self.true), 1e3 * worst[0], worst[1]))
        self.assertGreaterEqual(worst[0], self.margin, "true body within the margin at t=%s: %.6f m to %s" %
                                (worst[2], worst[0], worst[1]))

    def test_2_true_tip_tracks(self):
        t = np.array([m.header.stamp.to_sec() for m in self.true])
        tips = np.array([self.robot.tip(m.theta, m.phi) for m in self.true])
        t0 = self.steps[0].header.stamp.to_sec()
        errs = []
        for s in self.steps:
            due = s.header.stamp.to_sec() + self.dt
            if due - t0 < self.settle or due > t[-1] or due < t[0]:
                continue
            i = bisect.bisect_left(t, due)
            i = min(max(i, 1), len(t) - 1)
            a = (due - t[i - 1]) / max(t[i] - t[i - 1], 1e-9)
            tip = (1 - a) * tips[i - 1] + a * tips[i]
            errs.append(np.linalg.norm(tip - np.array([s.target.x, s.target.y, s.target.z])))
        self.assertGreater(len(errs), 0.8 * (len(self.steps) - self.settle / self.dt))
        errs = np.array(errs)
        rms = math.sqrt(float(np.mean(errs ** 2)))
        print("[%s] HIL: true tip vs target over %d steps after %.1f s: RMS %.3f mm, max %.3f mm, median %.3f mm "
              "(bound %.1f mm)" % (self.name, len(errs), self.settle, 1e3 * rms, 1e3 * errs.max(),
                                   1e3 * float(np.median(errs)), 1e3 * self.rms_bound))
        self.assertLessEqual(rms, self.rms_bound)

    def test_3_no_fault(self):
        self.assertEqual(self.latched[:1], [], "the controller latched")
        self.assertIsNotNone(self.rec.last_controller, "no controller_state")
        self.assertEqual(self.rec.last_controller.latches, 0, "the controller latched")
        enabled = [d for d in self.driver if d.state == MotorDriverState.ENABLED]
        self.assertTrue(enabled, "the driver was never ENABLED")
        after = self.driver[self.driver.index(enabled[0]):]
        bad = [(d.state_name, d.reason) for d in after if d.state != MotorDriverState.ENABLED]
        self.assertEqual(bad[:3], [], "the driver left ENABLED")
        self.assertEqual(after[-1].comm_lost, 0)


if __name__ == "__main__":
    rostest.rosrun(PKG, "check_hil", HilTest, sys.argv)
