#!/usr/bin/python3
"""rostest node (services.test): the services of kinematics_node (forward_kinematics), distance_node
(compute_distance) and tracker_node (solve_ik, load_scenario) against closed forms and each other, with their
rejection paths; tracker_node's /diagnostics; and a stale measured configuration (this node plays the robot: it
publishes the measured configuration, an echo of the setpoint, and stops it) gives HOLD naming it.
"""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from tf2_msgs.msg import TFMessage

sys.path.insert(0, __import__("os").path.dirname(__import__("os").path.abspath(__file__)))
from graph_util import InputPublisher, TrackerOutputs, same_configuration, sphere  # noqa: E402
from continuum_avoidance.msg import Configuration, ObstacleArray, TrackingStatus  # noqa: E402
from continuum_avoidance.srv import ComputeDistance, ForwardKinematics, LoadScenario, SolveIk  # noqa: E402

PKG = "continuum_avoidance"
L = 0.15  # segment length [m] (config/robot.yaml; base at the origin, identity)
R_BODY = 0.032  # disk radius = tube radius [m]
Q0 = [0.3, 0.0, 0.3, 0.0, 0.3, 0.0]
MOVING = (TrackingStatus.TRACKING, TrackingStatus.LIMITED, TrackingStatus.BLOCKED, TrackingStatus.UNREACHABLE,
          TrackingStatus.RECOVERING)


def config(q):
    return Configuration(theta=list(q[0::2]), phi=list(q[1::2]))


def xyz(p):
    return (p.x, p.y, p.z)


def dist(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


class Robot:
    """Publishes the measured configuration at 100 Hz: the latest setpoint (a kinematic robot without lag)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.q = config(Q0)
        self.on = True
        self.pub = rospy.Publisher("measured_configuration", Configuration, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("setpoint", Configuration, self._on_setpoint, queue_size=10, tcp_nodelay=True)
        rospy.Timer(rospy.Duration(0.01), self._send)

    def _on_setpoint(self, m):
        with self.lock:
            self.q = Configuration(theta=list(m.theta), phi=list(m.phi))

    def _send(self, _):
        with self.lock:
            if not self.on:
                return
            m = Configuration(theta=list(self.q.theta), phi=list(self.q.phi))
        m.header.stamp = rospy.Time.now()
        m.header.frame_id = "world"
        self.pub.publish(m)


class Services(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("services")
        cls.diag = Diagnostics()
        cls.out = TrackerOutputs()
        cls.robot = Robot()
        cls.inp = InputPublisher()
        cls.inp.set(target=(0.12, 0.10, 0.36), obstacles=[sphere("ball", 0.25, -0.2, 0.3, 0.05)])
        for name in ("forward_kinematics", "compute_distance", "solve_ik", "load_scenario"):
            rospy.wait_for_service(name, 20.0)
        cls.fk = rospy.ServiceProxy("forward_kinematics", ForwardKinematics)
        cls.distance = rospy.ServiceProxy("compute_distance", ComputeDistance)
        cls.ik = rospy.ServiceProxy("solve_ik", SolveIk)
        cls.load = rospy.ServiceProxy("load_scenario", LoadScenario)

    # forward_kinematics -------------------------------------------------------------------------------------------
    def test_fk_closed_form_one_bent_segment(self):
        th, ph = 0.7, 0.4
        r = self.fk(configuration=config([th, ph, 0.0, 0.0, 0.0, 0.0]))
        self.assertTrue(r.success, r.message)
        self.assertEqual(len(r.segment_ends), 3)
        self.assertEqual(len(r.disks), 18)
        rho = L / th  # the constant-curvature arc of segment 0, then two straight segments along its end tangent
        end0 = (rho * (1 - math.cos(th)) * math.cos(ph), rho * (1 - math.cos(th)) * math.sin(ph), rho * math.sin(th))
        tangent = (math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th))
        self.assertLess(dist(xyz(r.segment_ends[0]), end0), 1e-12)
        for k in (1, 2):
            self.assertLess(dist(xyz(r.segment_ends[k]), [e + k * L * t for e, t in zip(end0, tangent)]), 1e-12)
        self.assertLess(dist(xyz(r.tip.position), xyz(r.segment_ends[2])), 1e-12)
        self.assertLess(dist(xyz(r.disks[-1].position), xyz(r.tip.position)), 1e-12)
        self.assertLess(dist(xyz(r.disks[5].position), end0), 1e-12)
        # disk j of segment 0 at arc j L / 6: on the arc, at distance rho from its centre of curvature
        centre = (rho * math.cos(ph), rho * math.sin(ph), 0.0)
        for j in range(6):
            self.assertAlmostEqual(dist(xyz(r.disks[j].position), centre), rho, delta=1e-12)
        q = r.tip.orientation
        self.assertAlmostEqual(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2, 1.0, delta=1e-12)
        # the tip frame's z axis is the end tangent: R e_z = (2(xz + wy), 2(yz - wx), 1 - 2(x^2 + y^2))
        ez = (2 * (q.x * q.z + q.w * q.y), 2 * (q.y * q.z - q.w * q.x), 1 - 2 * (q.x ** 2 + q.y ** 2))
        self.assertLess(dist(ez, tangent), 1e-12)

    def test_tf_frames_of_a_configuration(self):
        """kinematics_node's tf for a configuration on its topic: world -> cr_base, cr_base -> every disk and the tip,
        at the closed-form positions, and equal to the forward_kinematics service's."""
        th, ph = 0.7, 0.4
        got = {}
        lock = threading.Lock()

        def on_tf(m):
            with lock:
                for t in m.transforms:
                    got[(t.header.frame_id, t.child_frame_id)] = t
        sub = rospy.Subscriber("/tf", TFMessage, on_tf, queue_size=100)
        pub = rospy.Publisher("configuration", Configuration, queue_size=10)
        c = config([th, ph, 0.0, 0.0, 0.0, 0.0])
        end = time.time() + 10.0
        while time.time() < end:
            c.header.stamp = rospy.Time.now()
            pub.publish(c)
            rospy.sleep(0.05)
            with lock:
                if ("cr_base", "cr_tip") in got and len(got) >= 20:
                    break
        sub.unregister()
        with lock:
            frames = dict(got)
        self.assertIn(("world", "cr_base"), frames)
        self.assertIn(("cr_base", "cr_tip"), frames)
        for i in range(1, 19):
            self.assertIn(("cr_base", "cr_disk_%d" % i), frames)
        base = frames[("world", "cr_base")].transform
        self.assertEqual(xyz(base.translation), (0.0, 0.0, 0.0))
        self.assertEqual((base.rotation.x, base.rotation.y, base.rotation.z, base.rotation.w), (0.0, 0.0, 0.0, 1.0))
        rho = L / th
        end0 = (rho * (1 - math.cos(th)) * math.cos(ph), rho * (1 - math.cos(th)) * math.sin(ph), rho * math.sin(th))
        tangent = (math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th))
        self.assertLess(dist(xyz(frames[("cr_base", "cr_disk_6")].transform.translation), end0), 1e-12)
        tip = xyz(frames[("cr_base", "cr_tip")].transform.translation)
        self.assertLess(dist(tip, [e + 2 * L * t for e, t in zip(end0, tangent)]), 1e-12)
        r = self.fk(configuration=c)
        for i in range(18):
            self.assertLess(dist(xyz(frames[("cr_base", "cr_disk_%d" % (i + 1))].transform.translation),
                                 xyz(r.disks[i].position)), 1e-12)

    def test_fk_rejects_bad_configurations(self):
        for q, word in (([0.3, 0.0, 0.3], "size"), ([0.3, 0.0, float("nan"), 0.0, 0.3, 0.0], "finite"),
                        ([-0.1, 0.0, 0.3, 0.0, 0.3, 0.0], "theta")):
            c = Configuration(theta=list(q[0::2]), phi=list(q[1::2])) if len(q) == 6 else \
                Configuration(theta=[0.3, 0.3], phi=[0.0, 0.0, 0.0])
            r = self.fk(configuration=c)
            self.assertFalse(r.success, "accepted %s" % q)
            self.assertTrue(r.message, "no message for %s" % q)
            self.assertEqual(len(r.disks), 0)

    # compute_distance ---------------------------------------------------------------------------------------------
    def test_distance_straight_body_and_sphere(self):
        straight = config([0.0] * 6)
        for cx, rs in ((0.10, 0.03), (0.06, 0.02), (0.04, 0.03)):  # separated, close, penetrating
            a = ObstacleArray(obstacles=[sphere("ball", cx, 0.0, 0.2, rs)])
            a.header.frame_id = "world"
            r = self.distance(configuration=straight, use_latest_obstacles=False, obstacles=a)
            self.assertTrue(r.success, r.message)
            exact = cx - rs - R_BODY  # the tube along z from 0 to 0.45 m
            d = r.clearances.min_distance
            # the convex pieces cover the tube from outside within 1 mm: never farther than the tube itself
            self.assertLessEqual(d, exact + 1e-6, "sphere at %.3f" % cx)
            self.assertGreater(d, exact - 1e-3, "sphere at %.3f" % cx)
            c = r.clearances.clearances[r.clearances.min_index]
            self.assertEqual(c.obstacle, "ball")
            self.assertTrue(c.trusted)
            self.assertFalse(c.culled)
            self.assertAlmostEqual(c.distance, d, delta=0.0)
            if exact > 0:
                self.assertAlmostEqual(dist(xyz(c.point_on_body), xyz(c.point_on_obstacle)), d, delta=1e-6)
                self.assertAlmostEqual(dist(xyz(c.point_on_obstacle), (cx, 0.0, 0.2)), rs, delta=1e-6)
                self.assertGreater(c.normal.x, 0.99)
            else:
                self.assertLess(d, 0.0)

    def test_distance_rejects_bad_obstacles_and_configurations(self):
        bad = sphere("bad_ball", 0.1, 0.0, 0.2, -0.01)
        r = self.distance(configuration=config([0.0] * 6), use_latest_obstacles=False,
                          obstacles=ObstacleArray(obstacles=[bad]))
        self.assertFalse(r.success)
        self.assertIn("bad_ball", r.message)
        r = self.distance(configuration=Configuration(theta=[0.1], phi=[0.0]), use_latest_obstacles=False,
                          obstacles=ObstacleArray())
        self.assertFalse(r.success)
        self.assertTrue(r.message)

    # solve_ik -----------------------------------------------------------------------------------------------------
    def test_solve_ik_reaches_a_reachable_target(self):
        goal = [0.5, 0.6, 0.4, -1.0, 0.3, 2.0]
        target = self.fk(configuration=config(goal)).tip.position
        r = self.ik(target=target, start=config(Q0), use_latest_obstacles=False, obstacles=ObstacleArray(),
                    max_steps=2000)
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.status, TrackingStatus.TRACKING, "%s: %s, error %.2e m after %d steps" % (
            r.status_name, r.message, r.error, r.steps))
        self.assertLess(r.error, rospy.get_param("/tracker_node/tracking_tolerance"))
        self.assertLessEqual(r.steps, 2000)
        # the returned tip is the FK of the returned configuration, and error its distance to the target
        tip = self.fk(configuration=r.configuration).tip.position
        self.assertLess(dist(xyz(tip), xyz(r.tip)), 1e-9)
        self.assertAlmostEqual(dist(xyz(r.tip), xyz(target)), r.error, delta=1e-9)
        self.assertTrue(math.isinf(r.min_clearance) or r.min_clearance > 1.0)

    def test_solve_ik_stops_at_the_margin_of_an_obstacle_around_the_target(self):
        # the target is the centre of a ball: blocked, the result keeps the margin (checked independently by
        # compute_distance) and the tip stays out of the ball inflated by the margin
        ball = sphere("ball", -0.10, 0.0, 0.35, 0.03)
        margin = rospy.get_param("/tracker_node/safety_margin")
        target = type(self.fk(configuration=config(Q0)).tip.position)(x=-0.10, y=0.0, z=0.35)
        r = self.ik(target=target, start=config(Q0), use_latest_obstacles=False,
                    obstacles=ObstacleArray(obstacles=[ball]), max_steps=300)
        self.assertTrue(r.success, r.message)
        self.assertNotEqual(r.status, TrackingStatus.TRACKING)
        self.assertGreaterEqual(r.min_clearance, margin - 1e-6)
        self.assertGreaterEqual(r.error, 0.03 + margin - 1e-6)
        d = self.distance(configuration=r.configuration, use_latest_obstacles=False,
                          obstacles=ObstacleArray(obstacles=[ball]))
        self.assertTrue(d.success, d.message)
        self.assertGreaterEqual(d.clearances.min_distance, margin - 1e-6, "independent check of the result")
        self.assertLess(r.error, 0.3, "the tracker did not move toward the target (%s)" % r.status_name)

    def test_solve_ik_rejects_bad_requests(self):
        p = self.fk(configuration=config(Q0)).tip.position
        nan = type(p)(x=float("nan"), y=0.1, z=0.3)
        r = self.ik(target=nan, start=config(Q0), use_latest_obstacles=False, obstacles=ObstacleArray(), max_steps=10)
        self.assertFalse(r.success)
        self.assertIn("target", r.message)
        r = self.ik(target=p, start=config(Q0), use_latest_obstacles=False, obstacles=ObstacleArray(), max_steps=0)
        self.assertFalse(r.success)
        self.assertIn("max_steps", r.message)
        r = self.ik(target=p, start=Configuration(theta=[0.1], phi=[0.0]), use_latest_obstacles=False,
                    obstacles=ObstacleArray(), max_steps=10)
        self.assertFalse(r.success)
        self.assertIn("start", r.message)
        r = self.ik(target=p, start=config(Q0), use_latest_obstacles=False,
                    obstacles=ObstacleArray(obstacles=[sphere("bad_ball", 0.1, 0.0, 0.2, float("nan"))]),
                    max_steps=10)
        self.assertFalse(r.success)
        self.assertIn("bad_ball", r.message)

    # load_scenario (last: it changes the node's margin) -----------------------------------------------------------
    def test_z_load_scenario(self):
        s = self.out.wait_for(lambda s: s.status in MOVING, 20.0)
        self.assertIsNotNone(s, "the tracker never tracked (last status %s)" % self.out.last_status())
        self.assertAlmostEqual(s.safety_margin, 0.004, delta=1e-12)  # the launch file's value
        r = self.load(scenario="no_such_scenario")
        self.assertFalse(r.success)
        self.assertIn("no_such_scenario", r.message)
        r = self.load(scenario="lab_box_circle")  # its base is raised by 5 cm: another robot pose than the node's
        self.assertFalse(r.success)
        self.assertIn("robot", r.message)
        r = self.load(scenario="sim3_dynamic_ball")
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.name, "sim3_dynamic_ball")
        self.assertGreater(r.steps, 0)
        mark = self.out.mark()
        s = self.out.wait_for(lambda s: abs(s.safety_margin - 0.005) < 1e-12 and s.status in MOVING, 10.0)
        self.assertIsNotNone(s, "the scenario's safety_margin 0.005 m never reached the status (last %s)" %
                             self.out.last_status())
        statuses, _ = self.out.since(mark)
        self.assertTrue(all(abs(x.safety_margin - 0.004) < 1e-12 or abs(x.safety_margin - 0.005) < 1e-12
                            for x in statuses))

    # stale measured configuration, diagnostics --------------------------------------------------------------------
    def test_stale_measured_configuration_holds_and_resumes(self):
        self.assertIsNotNone(self.out.wait_for(lambda s: s.status in MOVING, 20.0), "never tracked")
        timeout = rospy.get_param("/tracker_node/configuration_timeout")
        mark = self.out.mark()
        t_stop = rospy.Time.now()
        self.robot.on = False
        try:
            s = self.out.wait_for(lambda s: s.status == TrackingStatus.HOLD and s.configuration_stale, 3.0)
            self.assertIsNotNone(s, "no HOLD with configuration_stale")
            self.assertIn("stale measured configuration", s.text)
            delay = (s.header.stamp - t_stop).to_sec()
            self.assertGreater(delay, timeout - 0.05)
            self.assertLess(delay, timeout + 0.5)
            rospy.sleep(0.5)
            statuses, setpoints = self.out.since(mark)
            held = [sp for sp in setpoints if sp.header.stamp >= s.header.stamp]
            self.assertGreater(len(held), 10)
            for sp in held:
                self.assertTrue(same_configuration(sp, held[0]), "the setpoint moved while the robot was silent")
            self.assertTrue(all(x.status == TrackingStatus.HOLD for x in statuses if x.header.stamp >= s.header.stamp))
            self.assertTrue(self.wait_diag(lambda d: d["measured configuration stale"] == "True" and d.level == 1, 3.0),
                            "diagnostics do not show the stale configuration as a warning (last: %s)" % self.last_diag)
        finally:
            self.robot.on = True
        self.assertIsNotNone(self.out.wait_for(lambda s: s.status in MOVING and not s.configuration_stale, 5.0),
                             "no tracking after the measured configuration came back")

    def wait_diag(self, pred, timeout):
        """Waits for a new /diagnostics status of tracker_node for which pred(DiagView) holds."""
        end = time.time() + timeout
        self.last_diag = None
        self.diag.take()  # only statuses published from now on
        while time.time() < end:
            for d in self.diag.take():
                self.last_diag = d
                if pred(d):
                    return True
            time.sleep(0.05)
        return False

    def test_diagnostics_report_the_counters(self):
        self.assertIsNotNone(self.out.wait_for(lambda s: s.status in MOVING, 20.0), "never tracked")
        self.assertTrue(self.wait_diag(lambda d: int(d["steps"]) > 0 and d.level == 0 and d["target stale"] == "False" and
                                       d["obstacles stale"] == "False" and
                                       d["measured configuration stale"] == "False" and
                                       int(d["rejected targets"]) == 0 and
                                       float(d["rate [Hz]"]) == rospy.get_param("/tracker_node/rate"), 5.0),
                        "no OK tracker diagnostics with steps > 0 and the configured rate (last: %s)" % self.last_diag)


class Diagnostics:
    """Collects tracker_node's statuses from /diagnostics."""

    def __init__(self):
        self.lock = threading.Lock()
        self.statuses = []
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._on_diag, queue_size=100)

    def _on_diag(self, m):
        with self.lock:
            self.statuses.extend(DiagView(d, dict((kv.key, kv.value) for kv in d.values))
                                 for d in m.status if d.name.startswith("tracker_node"))

    def take(self):
        with self.lock:
            out, self.statuses = self.statuses, []
        return out


class DiagView:
    def __init__(self, status, values):
        self.level = ord(status.level) if isinstance(status.level, (bytes, str)) else status.level
        self.name = status.name
        self.values = values

    def __getitem__(self, k):
        return self.values[k]

    def __repr__(self):
        return "%s level %r %s" % (self.name, self.level, self.values)


if __name__ == "__main__":
    rostest.rosrun(PKG, "services", Services, sys.argv)
