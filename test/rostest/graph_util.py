"""Helpers of the rostest nodes: a recorder of the tracker's outputs and publishers of test inputs."""
import math
import threading

import rospy
from geometry_msgs.msg import PointStamped

from continuum_avoidance.msg import Configuration, ObstacleArray, SceneObstacle, TrackingStatus


def sphere(name, x, y, z, r):
    o = SceneObstacle()
    o.name = name
    o.type = SceneObstacle.SPHERE
    o.dimensions = [r]
    o.pose.position.x, o.pose.position.y, o.pose.position.z = x, y, z
    o.pose.orientation.w = 1.0
    return o


def box(name, x, y, z, sx, sy, sz):
    o = SceneObstacle()
    o.name = name
    o.type = SceneObstacle.BOX
    o.dimensions = [sx, sy, sz]
    o.pose.position.x, o.pose.position.y, o.pose.position.z = x, y, z
    o.pose.orientation.w = 1.0
    return o


class TrackerOutputs:
    """Keeps every TrackingStatus and setpoint of tracker_node."""

    def __init__(self):
        self.lock = threading.Lock()
        self.status = []
        self.setpoints = []
        rospy.Subscriber("tracking_status", TrackingStatus, self._on_status, queue_size=1000, tcp_nodelay=True)
        rospy.Subscriber("setpoint", Configuration, self._on_setpoint, queue_size=1000, tcp_nodelay=True)

    def _on_status(self, m):
        with self.lock:
            self.status.append(m)

    def _on_setpoint(self, m):
        with self.lock:
            self.setpoints.append(m)

    def mark(self):
        with self.lock:
            return len(self.status), len(self.setpoints)

    def since(self, mark):
        with self.lock:
            return self.status[mark[0]:], self.setpoints[mark[1]:]

    def last_status(self):
        with self.lock:
            return self.status[-1] if self.status else None

    def wait_for(self, pred, timeout, poll=0.01):
        """Waits until pred(last status) holds; returns that status or None."""
        end = rospy.get_rostime() + rospy.Duration(timeout)
        while not rospy.is_shutdown() and rospy.get_rostime() < end:
            s = self.last_status()
            if s is not None and pred(s):
                return s
            rospy.sleep(poll)
        return None


class InputPublisher:
    """Publishes a target and an obstacle array at fixed rates from a timer (the test changes them at will)."""

    def __init__(self, target_rate=100.0, obstacle_rate=50.0):
        self.target_pub = rospy.Publisher("target", PointStamped, queue_size=10, tcp_nodelay=True)
        self.obstacle_pub = rospy.Publisher("obstacles", ObstacleArray, queue_size=10, tcp_nodelay=True)
        self.lock = threading.Lock()
        self.target = (0.1, 0.1, 0.35)
        self.obstacles = []
        self.send_targets = True
        self.send_obstacles = True
        rospy.Timer(rospy.Duration(1.0 / target_rate), self._send_target)
        rospy.Timer(rospy.Duration(1.0 / obstacle_rate), self._send_obstacles)

    def _send_target(self, _):
        with self.lock:
            if not self.send_targets:
                return
            m = PointStamped()
            m.header.stamp = rospy.Time.now()
            m.header.frame_id = "world"
            m.point.x, m.point.y, m.point.z = self.target
        self.target_pub.publish(m)

    def _send_obstacles(self, _):
        with self.lock:
            if not self.send_obstacles:
                return
            a = ObstacleArray()
            a.header.stamp = rospy.Time.now()
            a.header.frame_id = "world"
            a.obstacles = list(self.obstacles)
        self.obstacle_pub.publish(a)

    def set(self, **kw):
        with self.lock:
            for k, v in kw.items():
                setattr(self, k, v)


def same_configuration(a, b, tol=0.0):
    return (len(a.theta) == len(b.theta) and all(abs(x - y) <= tol for x, y in zip(a.theta, b.theta)) and
            all(abs(x - y) <= tol for x, y in zip(a.phi, b.phi)))


def finite(m):
    return all(math.isfinite(v) for v in list(m.theta) + list(m.phi))


def wait_done(rec, timeout):
    """Waits (ROS time) until rec.done is set (trajectory_publisher/done), at most `timeout` seconds."""
    deadline = rospy.Time.now() + rospy.Duration(timeout)
    while not rospy.is_shutdown() and not rec.done and rospy.Time.now() < deadline:
        rospy.sleep(0.1)
