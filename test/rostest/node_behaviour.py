#!/usr/bin/python3
"""rostest node (node_behaviour.test): behaviour of two nodes that no scenario run checks on its own.

- obstacle_publisher's interactive markers: a drag in rviz arrives as an InteractiveMarkerFeedback POSE_UPDATE on
  obstacle_interaction/feedback; the obstacle array must then put that obstacle where it was dropped (a static one
  exactly, a moving one continuing its motion from there), leave the others alone, and ignore a non-finite pose.
- robot_sim_node's first-order lag: after a setpoint step the measured (u, v) = (theta cos phi, theta sin phi)
  follows uv1 + (uv0 - uv1) exp(-t / lag_time_constant).
"""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from visualization_msgs.msg import InteractiveMarkerFeedback

from continuum_avoidance.msg import Configuration, ObstacleArray

PKG = "continuum_avoidance"


class Latest:
    def __init__(self, topic, cls):
        self.lock = threading.Lock()
        self.msgs = []
        rospy.Subscriber(topic, cls, self._cb, queue_size=100, tcp_nodelay=True)

    def _cb(self, m):
        with self.lock:
            self.msgs.append(m)

    def last(self):
        with self.lock:
            return self.msgs[-1] if self.msgs else None

    def since(self, n):
        with self.lock:
            return self.msgs[n:]

    def count(self):
        with self.lock:
            return len(self.msgs)

    def wait(self, pred, timeout):
        end = time.time() + timeout
        while time.time() < end:
            m = self.last()
            if m is not None and pred(m):
                return m
            time.sleep(0.01)
        return None


def find(arr, name):
    return next(o for o in arr.obstacles if o.name == name)


def xyz(p):
    return (p.x, p.y, p.z)


class NodeBehaviour(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("node_behaviour")
        cls.obstacles = Latest("obstacles", ObstacleArray)
        cls.measured = Latest("measured_configuration", Configuration)
        cls.feedback = rospy.Publisher("obstacle_interaction/feedback", InteractiveMarkerFeedback, queue_size=10)
        cls.setpoint = rospy.Publisher("setpoint", Configuration, queue_size=10)

    def drag(self, name, p):
        fb = InteractiveMarkerFeedback()
        fb.header.frame_id = "world"
        fb.header.stamp = rospy.Time.now()
        fb.client_id = "/node_behaviour"
        fb.marker_name = name
        fb.control_name = "move_3d"
        fb.event_type = InteractiveMarkerFeedback.POSE_UPDATE
        fb.pose.position.x, fb.pose.position.y, fb.pose.position.z = p
        fb.pose.orientation.w = 1.0
        self.feedback.publish(fb)

    def test_dragging_obstacles(self):
        self.assertIsNotNone(self.obstacles.wait(lambda a: len(a.obstacles) > 0, 20.0), "no obstacle array")
        end = time.time() + 10.0
        while self.feedback.get_num_connections() == 0 and time.time() < end:
            time.sleep(0.05)
        self.assertGreater(self.feedback.get_num_connections(), 0, "obstacle_publisher has no feedback subscriber")
        before = self.obstacles.last()
        crate0, rod0 = find(before, "crate"), find(before, "rod")
        # A static obstacle is put exactly where it is dropped, its orientation kept.
        goal = (-0.20, 0.10, 0.25)
        self.drag("crate", goal)
        a = self.obstacles.wait(lambda a: math.dist(xyz(find(a, "crate").pose.position), goal) < 1e-9, 3.0)
        self.assertIsNotNone(a, "the crate never moved to %s (now %s)" % (
            goal, xyz(find(self.obstacles.last(), "crate").pose.position)))
        self.assertEqual(find(a, "crate").pose.orientation, crate0.pose.orientation)
        self.assertEqual(find(a, "rod").pose, rod0.pose, "an obstacle that was not dragged moved")
        # A non-finite drop is ignored.
        n = self.obstacles.count()
        self.drag("crate", (float("nan"), 0.0, 0.2))
        rospy.sleep(0.5)
        later = self.obstacles.since(n)
        self.assertGreater(len(later), 5)
        for m in later:
            self.assertLess(math.dist(xyz(find(m, "crate").pose.position), goal), 1e-9, "moved by a NaN drop")
        # A moving obstacle (the ball: -0.02 m/s along y) continues its motion from where it was dropped.
        drop = (0.30, 0.25, 0.22)
        t_drag = rospy.Time.now()
        self.drag("ball", drop)
        a = self.obstacles.wait(lambda a: abs(find(a, "ball").pose.position.x - drop[0]) < 1e-9 and
                                a.header.stamp > t_drag + rospy.Duration(0.5), 5.0)
        self.assertIsNotNone(a, "the ball was not dragged")
        b = find(a, "ball")
        dt = (a.header.stamp - t_drag).to_sec()
        self.assertAlmostEqual(b.pose.position.z, drop[2], delta=1e-9)
        self.assertAlmostEqual(b.pose.position.y, drop[1] - 0.02 * dt, delta=0.02 * 0.2)  # drag handled within 0.2 s
        self.assertLess(b.pose.position.y, drop[1] - 0.02 * (dt - 0.2))
        self.assertAlmostEqual(b.twist.linear.y, -0.02, delta=1e-12)

    def test_robot_sim_first_order_lag(self):
        tau = rospy.get_param("/robot_sim_node/lag_time_constant")
        self.assertGreater(tau, 0.0)
        m0 = self.measured.wait(lambda m: True, 20.0)
        self.assertIsNotNone(m0, "no measured configuration")
        end = time.time() + 10.0
        while self.setpoint.get_num_connections() == 0 and time.time() < end:
            time.sleep(0.05)
        u0 = [t * math.cos(p) for t, p in zip(m0.theta, m0.phi)]
        target = Configuration(theta=[0.6, 0.2, 0.5], phi=[0.0, 0.0, 0.0])
        u1 = [0.6, 0.2, 0.5]
        n = self.measured.count()
        t_step = rospy.Time.now()
        for _ in range(3):  # the setpoint holds: repeated, as the tracker would
            target.header.stamp = rospy.Time.now()
            self.setpoint.publish(target)
            rospy.sleep(0.02)
        rospy.sleep(8 * tau)
        for _ in range(3):
            self.setpoint.publish(target)
            rospy.sleep(0.02)
        samples = [m for m in self.measured.since(n) if m.header.stamp > t_step]
        self.assertGreater(len(samples), 20)
        worst = 0.0
        moved = [m for m in samples if abs(m.theta[0] * math.cos(m.phi[0]) - u0[0]) > 1e-9]
        self.assertTrue(moved, "the measured configuration never moved")
        t_first = moved[0].header.stamp  # the first sample after the setpoint arrived (one period or less)
        for m in moved:
            t = (m.header.stamp - t_first).to_sec()
            for k in range(3):
                u = m.theta[k] * math.cos(m.phi[k])
                # between the lag started one sample period (10 ms) before t_first and at t_first
                lo = u1[k] + (u0[k] - u1[k]) * math.exp(-(t + 0.011) / tau)
                hi = u1[k] + (u0[k] - u1[k]) * math.exp(-t / tau)
                worst = max(worst, min(abs(u - lo), abs(u - hi)) if not (min(lo, hi) - 1e-9 <= u <= max(lo, hi) + 1e-9)
                            else 0.0)
        self.assertLess(worst, 2e-3, "measured (u) outside the first-order envelope by %.2e rad" % worst)
        last = moved[-1]
        for k in range(3):
            self.assertAlmostEqual(last.theta[k], u1[k], delta=abs(u1[k] - u0[k]) * math.exp(-7) + 1e-6)
        # halfway in time constants: a lag, not a jump
        mid = [m for m in moved if (m.header.stamp - t_first).to_sec() < 0.5 * tau]
        self.assertTrue(mid)
        self.assertLess(abs(mid[0].theta[0] - u0[0]), 0.5 * abs(u1[0] - u0[0]), "the first sample jumped to the setpoint")


if __name__ == "__main__":
    rostest.rosrun(PKG, "node_behaviour", NodeBehaviour, sys.argv)
