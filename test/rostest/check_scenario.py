#!/usr/bin/python3
"""rostest node (test/rostest/scenario.test): runs one shipped scenario through the ROS graph (sim.launch, headless)
and checks, from the TrackingStatus stream and an independent clearance check of the published setpoints
(ca_check.py), zero margin violations and the same error bounds as the offline runner (cr_cli track).

Private parameters: scenario (name), timeout (s).
"""
import bisect
import json
import math
import os
import subprocess
import sys
import tempfile
import threading
import unittest

import rospy
import rostest
from std_msgs.msg import Bool

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ca_check  # noqa: E402
from graph_util import wait_done  # noqa: E402
from continuum_avoidance.msg import Configuration, ObstacleArray, TrackingStatus  # noqa: E402

PKG = "continuum_avoidance"


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.status, self.setpoints, self.obstacles = [], {}, []
        self.done = False
        rospy.Subscriber("tracking_status", TrackingStatus, self.on_status, queue_size=2000, tcp_nodelay=True)
        rospy.Subscriber("setpoint", Configuration, self.on_setpoint, queue_size=2000, tcp_nodelay=True)
        rospy.Subscriber("obstacles", ObstacleArray, self.on_obstacles, queue_size=2000, tcp_nodelay=True)
        rospy.Subscriber("trajectory_publisher/done", Bool, self.on_done, queue_size=1)

    def on_status(self, m):
        with self.lock:
            if not self.done:
                self.status.append(m)

    def on_setpoint(self, m):
        with self.lock:
            self.setpoints[m.header.stamp] = m

    def on_obstacles(self, m):
        with self.lock:
            self.obstacles.append(m)

    def on_done(self, m):
        if m.data:
            with self.lock:
                self.done = True


class ScenarioTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_scenario")
        cls.name = rospy.get_param("~scenario")
        cls.scenario_file = ca_check.scenario_path(cls.name)
        cls.cli = ca_check.cr_cli()
        timeout = float(rospy.get_param("~timeout", 240.0))
        cls.rec = Recorder()
        # The offline run of the same scenario, for the error bounds.
        tmp = tempfile.mkdtemp(prefix="ca_scenario_")
        cls.summary_file = os.path.join(tmp, "summary.json")
        subprocess.check_call([cls.cli, "track", cls.scenario_file, "--out", os.path.join(tmp, "run.csv"),
                               "--summary", cls.summary_file], stdout=subprocess.DEVNULL)
        with open(cls.summary_file) as f:
            cls.offline = json.load(f)
        wait_done(cls.rec, timeout)
        rospy.sleep(0.2)
        with cls.rec.lock:
            cls.steps = [s for s in cls.rec.status if s.steps > 0]
            cls.setpoints = dict(cls.rec.setpoints)
            cls.obstacles = list(cls.rec.obstacles)
        _, cls.robot = ca_check.load_scenario(cls.scenario_file)
        cls.dt = 1.0 / float(rospy.get_param("/tracker_node/rate"))
        print("[%s] offline: %s" % (cls.name, json.dumps(cls.offline)))

    def test_0_trajectory_completed(self):
        self.assertTrue(self.rec.done, "the trajectory publisher never reported done")
        n_off = int(self.offline["steps"])
        # Every target gives at least one step (target-triggered); the timer can add a few.
        self.assertGreaterEqual(len(self.steps), int(0.95 * n_off), "too few tracker steps online")

    def test_1_no_invalid_input_and_few_holds(self):
        names = [s.status_name for s in self.steps]
        self.assertEqual(names.count("INVALID_INPUT"), 0)
        off_hold = int(self.offline["status_counts"].get("HOLD", 0))
        stale = [s.text for s in self.steps if s.target_stale or s.obstacles_stale or s.configuration_stale]
        self.assertLessEqual(len(stale), 2, "stale inputs during a nominal run: %s" % stale[:3])
        self.assertLessEqual(names.count("HOLD"), off_hold + max(3, int(0.02 * len(names))))

    def test_2_status_clearance(self):
        """No margin violation, except while RECOVERING from a start already inside the margin (as offline)."""
        bad = [(s.header.stamp.to_sec(), s.min_clearance, s.closest_obstacle) for s in self.steps
               if s.min_clearance < s.safety_margin - 1e-9 and s.status != TrackingStatus.RECOVERING]
        self.assertEqual(bad, [], "TrackingStatus reports margin violations outside RECOVERING")
        n_on = len([s for s in self.steps if s.min_clearance < s.safety_margin - 1e-9])
        self.assertLessEqual(n_on, int(self.offline["margin_violations"]),
                             "more margin violations online than offline")

    def test_3_independent_clearance(self):
        """Every published setpoint (but RECOVERING ones, which start inside the margin), sampled densely, against the obstacles as published (advanced to the step's
        time and to its end, where the tracker evaluates them)."""
        stamps_obs = [o.header.stamp for o in self.obstacles]
        self.assertTrue(self.obstacles, "no obstacle message received")
        worst = (float("inf"), None, None)
        checked = 0
        for s in self.steps:
            sp = self.setpoints.get(s.header.stamp)
            if sp is None or s.status == TrackingStatus.RECOVERING:
                continue
            i = bisect.bisect_right(stamps_obs, s.header.stamp) - 1
            if i < 0:
                continue
            obs = self.obstacles[i]
            if not obs.obstacles:
                continue
            base_dt = (s.header.stamp - obs.header.stamp).to_sec()
            for dt in (base_dt, base_dt + self.dt):
                d, name = ca_check.min_clearance(self.robot, sp.theta, sp.phi, obs.obstacles, dt, ds=0.001, rim=64)
                if d < worst[0]:
                    worst = (d, name, s.header.stamp.to_sec())
            checked += 1
        recovering = len([s for s in self.steps if s.status == TrackingStatus.RECOVERING])
        self.assertGreater(checked, 0.9 * (len(self.steps) - recovering))
        margin = self.steps[0].safety_margin
        print("[%s] independent check: %d setpoints, min sampled clearance %.6f m (%s), margin %.4f m" %
              (self.name, checked, worst[0], worst[1], margin))
        if self.obstacles[0].obstacles:
            self.assertGreaterEqual(worst[0], margin - 1e-6, "setpoint at t=%s violates the margin: %.6f m to %s" %
                                    (worst[2], worst[0], worst[1]))

    def test_4_error_bounds(self):
        """TRACKING steps: independent FK error of the setpoint <= the tracking tolerance (offline bound, 0.1 mm);
        mean error and the TRACKING share close to the offline run's."""
        worst = 0.0
        tracking = [s for s in self.steps if s.status == TrackingStatus.TRACKING and not s.region_mode]
        for s in tracking:
            sp = self.setpoints.get(s.header.stamp)
            if sp is None:
                continue
            tip = self.robot.tip(sp.theta, sp.phi)
            e = math.sqrt((tip[0] - s.target.x) ** 2 + (tip[1] - s.target.y) ** 2 + (tip[2] - s.target.z) ** 2)
            self.assertAlmostEqual(e, s.error, delta=1e-7, msg="TrackingStatus.error disagrees with the setpoint")
            worst = max(worst, e)
        self.assertLessEqual(worst, 1e-4 + 1e-9, "TRACKING step with an error above 0.1 mm")
        share_on = len([s for s in self.steps if s.status == TrackingStatus.TRACKING]) / float(len(self.steps))
        share_off = self.offline["status_counts"].get("TRACKING", 0) / float(self.offline["steps"])
        err_on = sum(s.error for s in self.steps) / len(self.steps)
        print("[%s] online: %d steps, TRACKING %.1f %% (offline %.1f %%), error mean %.3f mm (offline %.3f mm), "
              "TRACKING error max %.4f mm (offline %.4f mm)" %
              (self.name, len(self.steps), 100 * share_on, 100 * share_off, 1e3 * err_on,
               1e3 * self.offline["error_mean"], 1e3 * worst, 1e3 * self.offline.get("error_tracking_max", 0.0)))
        self.assertGreaterEqual(share_on, share_off - 0.10)
        self.assertLessEqual(err_on, 1.5 * self.offline["error_mean"] + 0.002)

    def test_5_checker_matches_cr_cli_fk(self):
        """The independent checker's FK agrees with cr_cli fk (so both conventions are the same)."""
        for q in ([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.6, 0.0, 0.5, 2.0, 0.4, -2.0], [1.9, -3.0, 0.01, 1.0, 1.2, 0.5]):
            out = json.loads(subprocess.check_output([self.cli, "fk", "--robot",
                                                      os.path.join(ca_check.package_dir(), "config", "robot.yaml"),
                                                      "--q", " ".join(map(str, q))]))
            robot = ca_check.Robot(os.path.join(ca_check.package_dir(), "config", "robot.yaml"))
            tip = robot.tip(q[0::2], q[1::2])
            for a, b in zip(tip, out["tip"]["position"]):
                self.assertAlmostEqual(a, b, delta=1e-9)


if __name__ == "__main__":
    rostest.rosrun(PKG, "check_scenario", ScenarioTest, sys.argv)
