#!/usr/bin/python3
"""rostest node (tracker_timing.test): tracker_node's step timing with step_on_target at 50 Hz (period P = 20 ms).

- On-time targets: every target steps at once (latency_us >= 0), the steps are as many as the targets, and the
  timer steps after a target's step only where no target came for 1.2 P.
- Late targets (every 4th one 0.7 P late): the timer steps once 1.2 P after the last target's step (on its 4-per-
  period poll grid, so by 1.45 P), so no gap between steps reaches the 1.7 P the late target leaves.
- No targets: the timer alone keeps the rate (P, not its poll period P / 4).
Each phase's statuses are told apart by their stamps; a status with latency_us < 0 came from the timer.
"""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PointStamped

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from graph_util import InputPublisher, TrackerOutputs, sphere  # noqa: E402

PKG = "continuum_avoidance"
P = 1.0 / 50.0


def pct(v, p):
    s = sorted(v)
    return s[min(len(s) - 1, int(p / 100.0 * len(s)))]


class TrackerTiming(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("tracker_timing")
        cls.out = TrackerOutputs()
        cls.inp = InputPublisher(target_rate=50.0)
        cls.inp.set(send_targets=False, obstacles=[sphere("far", 1.0, 1.0, 1.0, 0.05)])
        cls.target_pub = rospy.Publisher("target", PointStamped, queue_size=10, tcp_nodelay=True)
        # Wait for the graph: the tracker's status, and its subscription to our targets.
        deadline = time.time() + 30.0
        while time.time() < deadline and (cls.out.last_status() is None or cls.target_pub.get_num_connections() < 1):
            time.sleep(0.05)

    def send_targets(self, seconds, late_every=0, lateness=0.0):
        """Publishes targets every P on an absolute schedule for `seconds`; every `late_every`-th one `lateness` s
        late (the schedule of the others unchanged). Returns the ROS window [t0, t1] and the late targets' count."""
        t0 = rospy.Time.now()
        start = time.monotonic()
        n = int(round(seconds / P))
        late = 0
        for k in range(n):
            due = start + k * P
            if late_every and k % late_every == late_every - 1:
                due += lateness
                late += 1
            time.sleep(max(0.0, due - time.monotonic()))
            m = PointStamped()
            m.header.stamp = rospy.Time.now()
            m.header.frame_id = "world"
            m.point.x, m.point.y, m.point.z = 0.05, 0.0, 0.43
            self.target_pub.publish(m)
        return t0, rospy.Time.now(), late

    def window(self, mark, t0, t1):
        st, _ = self.out.since(mark)
        return [s for s in st if t0 <= s.header.stamp <= t1]

    def gaps(self, st):
        return [(b.header.stamp - a.header.stamp).to_sec() for a, b in zip(st, st[1:])]

    def test_1_on_time_targets_are_not_doubled(self):
        self.assertIsNotNone(self.out.last_status(), "no TrackingStatus from tracker_node")
        self.send_targets(1.0)  # warm up: the tracker has a target, the robot a setpoint
        mark = self.out.mark()
        t0, t1, _ = self.send_targets(4.0)
        time.sleep(0.2)
        st = self.window(mark, t0 + rospy.Duration(0.1), t1)
        n_targets = 4.0 / P - 5
        self.assertGreater(len(st), 0.9 * n_targets, "%d statuses for ~%d targets" % (len(st), n_targets))
        self.assertLess(len(st), 1.1 * n_targets, "%d statuses for ~%d on-time targets: steps doubled"
                        % (len(st), n_targets))
        # A timer step follows a target's step only when no target came for 1.2 P (one this test sent late, on a
        # loaded machine); after a timer step the next one is due a period later (test 3).
        early = [(b.header.stamp - a.header.stamp).to_sec() for a, b in zip(st, st[1:])
                 if a.latency_us >= 0 and b.latency_us < 0 and (b.header.stamp - a.header.stamp).to_sec() < 1.15 * P]
        self.assertEqual(early, [], "timer steps within 1.15 P of a target's step [ms]: %s"
                         % ", ".join("%.1f" % (1e3 * g) for g in early))

    def test_2_late_targets_are_covered_by_the_timer(self):
        mark = self.out.mark()
        t0, t1, late = self.send_targets(4.0, late_every=4, lateness=0.7 * P)
        time.sleep(0.2)
        st = self.window(mark, t0 + rospy.Duration(0.1), t1)
        timer = [s for s in st if s.latency_us < 0]
        g = self.gaps(st)
        # Each late target leaves 1.7 P after its predecessor; the timer must step in between, by 1.45 P.
        self.assertGreaterEqual(len(timer), 0.8 * late, "%d timer steps for %d late targets" % (len(timer), late))
        self.assertLessEqual(len(timer), 1.2 * late + 5, "%d timer steps for %d late targets" % (len(timer), late))
        self.assertLess(pct(g, 95), 1.5 * P, "95th percentile of the gaps between steps %.1f ms (P = %.0f ms)"
                        % (1e3 * pct(g, 95), 1e3 * P))

    def test_3_without_targets_the_timer_keeps_the_rate(self):
        self.send_targets(0.5)
        time.sleep(0.3)  # the last target's step is behind us
        mark = self.out.mark()
        t0 = rospy.Time.now()
        time.sleep(3.0)
        t1 = rospy.Time.now()
        st = self.window(mark, t0, t1)
        g = self.gaps(st)
        self.assertTrue(all(s.latency_us < 0 for s in st), "a target-triggered step without targets")
        self.assertGreater(len(st), 0.85 * 3.0 / P, "%d statuses in 3 s at 50 Hz" % len(st))
        self.assertLess(len(st), 1.15 * 3.0 / P, "%d statuses in 3 s at 50 Hz: the poll rate leaks" % len(st))
        self.assertAlmostEqual(pct(g, 50), P, delta=0.1 * P)


if __name__ == "__main__":
    rostest.rosrun(PKG, "tracker_timing", TrackerTiming, sys.argv)
