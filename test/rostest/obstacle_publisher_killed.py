#!/usr/bin/python3
"""rostest node (obstacle_publisher_killed.test): on a running sim, kills obstacle_publisher mid-run and checks that
the tracker holds within obstacle_timeout (+ one period and some slack), says "stale obstacles", keeps the setpoint
still from then on, and that distance_node stops publishing clearances (it never uses old obstacles as current).
"""
import os
import subprocess
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from graph_util import TrackerOutputs, same_configuration  # noqa: E402
from continuum_avoidance.msg import ClearanceArray, TrackingStatus  # noqa: E402

PKG = "continuum_avoidance"


class Killed(unittest.TestCase):
    def test_hold_when_obstacle_publisher_dies(self):
        out = TrackerOutputs()
        clearances = []
        # The publication stamp, not the receipt time: a loaded machine delays delivery, not what the node did.
        rospy.Subscriber("clearances", ClearanceArray, lambda m: clearances.append(m.header.stamp), queue_size=100)
        s = out.wait_for(lambda s: s.steps > 50 and s.status != TrackingStatus.HOLD, 60.0)
        self.assertIsNotNone(s, "the sim never started tracking")
        self.assertGreater(len(clearances), 0, "no clearances before the kill")
        timeout = rospy.get_param("/tracker_node/obstacle_timeout")
        mark = out.mark()
        t_kill = rospy.Time.now()
        subprocess.check_call(["rosnode", "kill", "/obstacle_publisher"], stdout=subprocess.DEVNULL)
        h = out.wait_for(lambda s: s.status == TrackingStatus.HOLD and s.obstacles_stale, timeout + 3.0)
        self.assertIsNotNone(h, "no HOLD with obstacles_stale after the obstacle publisher died")
        self.assertIn("stale obstacles", h.text)
        delay = (h.header.stamp - t_kill).to_sec()
        print("HOLD %.3f s after the kill (obstacle_timeout %.2f s): %s" % (delay, timeout, h.text))
        self.assertLess(delay, timeout + 0.5)
        rospy.sleep(1.0)
        statuses, setpoints = out.since(mark)
        held = [sp for sp in setpoints if sp.header.stamp >= h.header.stamp]
        self.assertGreater(len(held), 50)
        for sp in held:
            self.assertTrue(same_configuration(sp, held[0]), "the setpoint moved after the obstacles went stale")
        self.assertTrue(all(x.status == TrackingStatus.HOLD for x in statuses if x.header.stamp >= h.header.stamp))
        late = [t for t in clearances if (t - t_kill).to_sec() > timeout + 0.3]
        self.assertEqual(late, [], "distance_node kept publishing clearances from stale obstacles")


if __name__ == "__main__":
    rospy.init_node("obstacle_publisher_killed")
    rostest.rosrun(PKG, "obstacle_publisher_killed", Killed, sys.argv)
