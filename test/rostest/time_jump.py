#!/usr/bin/python3
"""rostest node (time_jump.test): under use_sim_time, this node drives /clock (1 ms of sim time per ms), publishes
targets and obstacles, then jumps the clock back by 1.5 s (as rosbag play --loop does) and checks that no node is
wedged: the tracker resets (a HOLD saying so or restarting from the measured configuration), then steps again with
the new times; the robot simulator, kinematics_node (tf) and distance_node keep publishing with the new times.
"""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PointStamped
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from graph_util import sphere  # noqa: E402
from continuum_avoidance.msg import ClearanceArray, Configuration, ObstacleArray, TrackingStatus  # noqa: E402

PKG = "continuum_avoidance"


class TimeJump(unittest.TestCase):
    def test_backward_jump(self):
        clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        target_pub = rospy.Publisher("target", PointStamped, queue_size=10)
        obs_pub = rospy.Publisher("obstacles", ObstacleArray, queue_size=10)
        lock = threading.Lock()
        seen = {"status": [], "measured": [], "tf": [], "clearances": []}

        def keep(key):
            def cb(m):
                stamp = m.transforms[0].header.stamp if key == "tf" else m.header.stamp
                with lock:
                    seen[key].append((stamp.to_sec(), m))
            return cb
        rospy.Subscriber("tracking_status", TrackingStatus, keep("status"), queue_size=1000)
        rospy.Subscriber("measured_configuration", Configuration, keep("measured"), queue_size=1000)
        rospy.Subscriber("/tf", TFMessage, keep("tf"), queue_size=1000)
        rospy.Subscriber("clearances", ClearanceArray, keep("clearances"), queue_size=1000)
        sim = {"t": 100.0}
        stop = [False]

        def drive():
            k = 0
            while not stop[0]:
                with lock:
                    sim["t"] += 0.001
                    t = sim["t"]
                c = Clock()
                c.clock = rospy.Time.from_sec(t)
                clock_pub.publish(c)
                k += 1
                if k % 10 == 0:
                    m = PointStamped()
                    m.header.stamp = c.clock
                    m.header.frame_id = "world"
                    m.point.x, m.point.y, m.point.z = 0.1, 0.1, 0.36
                    target_pub.publish(m)
                if k % 20 == 0:
                    a = ObstacleArray()
                    a.header.stamp = c.clock
                    a.header.frame_id = "world"
                    a.obstacles = [sphere("ball", 0.25, -0.2, 0.3, 0.05)]
                    obs_pub.publish(a)
                time.sleep(0.001)
        th = threading.Thread(target=drive)
        th.start()
        try:
            wall_end = time.time() + 30.0
            while time.time() < wall_end:
                with lock:
                    ok = any(m.steps > 20 for _, m in seen["status"])
                if ok:
                    break
                time.sleep(0.05)
            self.assertTrue(ok, "the tracker never stepped under sim time")
            time.sleep(0.5)
            with lock:
                t_jump_from = sim["t"]
                sim["t"] -= 1.5
                t_after = sim["t"]
                marks = {k: len(v) for k, v in seen.items()}
            time.sleep(3.0)
            with lock:
                after = {k: [x for x in v[marks[k]:] if x[0] < t_jump_from - 0.5] for k, v in seen.items()}
            for key in ("status", "measured", "tf", "clearances"):
                self.assertGreater(len(after[key]), 20, "%s stopped after the backward time jump" % key)
            st = [m for _, m in after["status"]]
            moving = [m for m in st if m.status not in (TrackingStatus.HOLD, TrackingStatus.INVALID_INPUT)]
            self.assertGreater(len(moving), 20, "the tracker did not resume stepping after the jump: %s" %
                               sorted(set(m.text for m in st))[:3])
            self.assertTrue(all(t >= t_after - 0.01 for t, _ in after["status"]))
        finally:
            stop[0] = True
            th.join()


if __name__ == "__main__":
    rospy.init_node("time_jump")
    rostest.rosrun(PKG, "time_jump", TimeJump, sys.argv)
