#!/usr/bin/python3
"""rostest node (bad_inputs.test): tracker_node + robot_sim_node, with this node publishing the target and the
obstacles. Checks the bad-input paths: a NaN/infinite target and malformed obstacle arrays are rejected and counted
with the setpoint unchanged (INVALID_INPUT), and tracking resumes with good input; a silent target stream or
obstacle source gives HOLD with the status naming the stale input, and the setpoint is held.
"""
import copy
import math
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, __import__("os").path.dirname(__import__("os").path.abspath(__file__)))
from graph_util import InputPublisher, TrackerOutputs, box, same_configuration, sphere, finite  # noqa: E402
from continuum_avoidance.msg import TrackingStatus  # noqa: E402

PKG = "continuum_avoidance"
GOOD_TARGET = (0.12, 0.10, 0.36)
GOOD_OBSTACLES = [sphere("ball", 0.25, -0.2, 0.3, 0.05), box("wall", -0.3, 0.0, 0.2, 0.05, 0.4, 0.4)]
MOVING = (TrackingStatus.TRACKING, TrackingStatus.LIMITED, TrackingStatus.BLOCKED, TrackingStatus.UNREACHABLE,
          TrackingStatus.RECOVERING)


class BadInputs(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("bad_inputs")
        cls.out = TrackerOutputs()
        cls.inp = InputPublisher()
        cls.inp.set(target=GOOD_TARGET, obstacles=list(GOOD_OBSTACLES))

    def settle_good(self):
        """Good inputs until the tracker tracks again."""
        self.inp.set(target=GOOD_TARGET, obstacles=list(GOOD_OBSTACLES), send_targets=True, send_obstacles=True)
        s = self.out.wait_for(lambda s: s.status in MOVING and s.steps > 0, 20.0)
        self.assertIsNotNone(s, "the tracker never ran a step with good inputs (last status: %s)" %
                             self.out.last_status())
        rospy.sleep(0.5)
        return s

    def check_rejected(self, what, apply, counter):
        before = self.settle_good()
        n0 = getattr(before, counter)
        mark = self.out.mark()
        apply()
        s = self.out.wait_for(lambda s: s.status == TrackingStatus.INVALID_INPUT, 3.0)
        self.assertIsNotNone(s, "%s: no INVALID_INPUT status" % what)
        rospy.sleep(0.3)
        statuses, setpoints = self.out.since(mark)
        self.assertGreater(getattr(self.out.last_status(), counter), n0, "%s: not counted in %s" % (what, counter))
        # From the first INVALID_INPUT on, the setpoint does not change and stays finite.
        first = next(i for i, x in enumerate(statuses) if x.status == TrackingStatus.INVALID_INPUT)
        stamp = statuses[first].header.stamp
        held = [sp for sp in setpoints if sp.header.stamp >= stamp]
        self.assertGreater(len(held), 5)
        for sp in held:
            self.assertTrue(finite(sp))
            self.assertTrue(same_configuration(sp, held[0]), "%s: the setpoint changed on rejected input" % what)
        after_first = [x for x in statuses[first:]]
        self.assertTrue(all(x.status == TrackingStatus.INVALID_INPUT for x in after_first),
                        "%s: %s" % (what, sorted(set(x.status_name for x in after_first))))
        self.assertIn("rejected", statuses[-1].text)
        # Good input again: tracking resumes.
        self.settle_good()
        return statuses[-1].text

    def test_nan_target(self):
        text = self.check_rejected("NaN target", lambda: self.inp.set(target=(float("nan"), 0.1, 0.3)),
                                   "rejected_targets")
        self.assertIn("non-finite", text)

    def test_infinite_target(self):
        self.check_rejected("infinite target", lambda: self.inp.set(target=(0.1, float("inf"), 0.3)),
                            "rejected_targets")

    def malformed(self, mutate):
        obs = copy.deepcopy(GOOD_OBSTACLES)
        mutate(obs)
        return lambda: self.inp.set(obstacles=obs)

    def test_negative_radius(self):
        def m(obs):
            obs[0].dimensions = [-0.05]
        text = self.check_rejected("negative radius", self.malformed(m), "rejected_obstacle_arrays")
        self.assertIn("ball", text)

    def test_nan_size(self):
        def m(obs):
            obs[1].dimensions = [0.05, float("nan"), 0.4]
        text = self.check_rejected("NaN box size", self.malformed(m), "rejected_obstacle_arrays")
        self.assertIn("wall", text)

    def test_wrong_dimension_count(self):
        def m(obs):
            obs[1].dimensions = [0.05, 0.4]
        text = self.check_rejected("box with 2 dimensions", self.malformed(m), "rejected_obstacle_arrays")
        self.assertIn("wall.dimensions", text)

    def test_zero_quaternion(self):
        def m(obs):
            obs[0].pose.orientation.w = 0.0
        text = self.check_rejected("zero quaternion", self.malformed(m), "rejected_obstacle_arrays")
        self.assertIn("orientation", text)

    def test_duplicate_names(self):
        def m(obs):
            obs[1].name = "ball"
        text = self.check_rejected("duplicate names", self.malformed(m), "rejected_obstacle_arrays")
        self.assertIn("duplicate", text)

    def test_nan_position(self):
        def m(obs):
            obs[0].pose.position.y = float("nan")
        self.check_rejected("NaN position", self.malformed(m), "rejected_obstacle_arrays")

    def check_stale(self, what, stop, flag, word):
        self.settle_good()
        mark = self.out.mark()
        t_stop = rospy.Time.now()
        stop()
        s = self.out.wait_for(lambda s: s.status == TrackingStatus.HOLD and getattr(s, flag), 3.0)
        self.assertIsNotNone(s, "%s: no HOLD with %s" % (what, flag))
        self.assertIn(word, s.text)
        delay = (s.header.stamp - t_stop).to_sec()
        rospy.sleep(0.5)
        statuses, setpoints = self.out.since(mark)
        held = [sp for sp in setpoints if sp.header.stamp >= s.header.stamp]
        self.assertGreater(len(held), 10, "%s: the setpoint is not republished while holding" % what)
        for sp in held:
            self.assertTrue(same_configuration(sp, held[0]), "%s: the setpoint moved while holding" % what)
        later = [x for x in statuses if x.header.stamp >= s.header.stamp]
        self.assertTrue(all(x.status == TrackingStatus.HOLD for x in later))
        self.settle_good()
        return delay

    def test_target_stream_stops(self):
        timeout = rospy.get_param("/tracker_node/target_timeout")
        delay = self.check_stale("target stops", lambda: self.inp.set(send_targets=False), "target_stale",
                                 "stale target")
        self.assertGreater(delay, timeout - 0.05)
        self.assertLess(delay, timeout + 0.5)

    def test_obstacle_source_silent(self):
        timeout = rospy.get_param("/tracker_node/obstacle_timeout")
        delay = self.check_stale("obstacles stop", lambda: self.inp.set(send_obstacles=False), "obstacles_stale",
                                 "stale obstacles")
        self.assertGreater(delay, timeout - 0.05)
        self.assertLess(delay, timeout + 0.5)

    def test_empty_obstacle_array_is_valid(self):
        self.settle_good()
        self.inp.set(obstacles=[])
        s = self.out.wait_for(lambda s: s.status in MOVING and s.closest_obstacle == "", 3.0)
        self.assertIsNotNone(s, "an empty obstacle array should be a valid scene")
        self.assertTrue(math.isinf(s.min_clearance) or s.min_clearance > 1.0)


if __name__ == "__main__":
    rostest.rosrun(PKG, "bad_inputs", BadInputs, sys.argv)
