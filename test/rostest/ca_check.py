"""Independent checks for the rostests: PCC forward kinematics of the exact tube written again from
doc/conventions.md (not the core's code), dense samples of the tube, and exact signed distances from points to the
obstacle shapes of an ObstacleArray message. Used to check the configurations the ROS graph publishes.

The tube of segment k: disks of radius r_k perpendicular to the backbone at every arc length; sampled every
`ds` metres of arc, each disk by its rim (`rim` points), a ring at r/2 and its centre. The samples are points of the
tube, so the sampled distance is >= the true distance by at most about the sample spacing (ds / 2 along the arc,
r (1 - cos(pi / rim)) around it): a check `sampled >= margin` misses only violations smaller than that.
"""
import math
import os

import numpy as np
import yaml


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def quat_matrix(x, y, z, w):
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class Robot:
    """Segments (length, disk_radius, theta_max) and the base pose, read from the robot file (and a scenario's
    robot_base)."""

    def __init__(self, robot_file, scenario_file=None):
        with open(robot_file) as f:
            doc = yaml.safe_load(f)
        self.segments = [(float(s["length"]), float(s["disk_radius"]), float(s["theta_max"])) for s in doc["segments"]]
        base = doc.get("base", {}) or {}
        if scenario_file:
            with open(scenario_file) as f:
                sc = yaml.safe_load(f)
            if sc.get("robot_base"):
                base = sc["robot_base"]
        self.base_p = np.array(base.get("position", [0.0, 0.0, 0.0]), dtype=float)
        if "quaternion" in base:
            self.base_R = quat_matrix(*base["quaternion"])
        else:
            self.base_R = rpy_matrix(*base.get("rpy", [0.0, 0.0, 0.0]))

    @staticmethod
    def local(L, theta, phi, sigma):
        """Frame at arc sigma of a segment in its base frame (doc/conventions.md)."""
        a = theta * sigma / L
        if abs(theta) < 1e-9:
            p = np.array([0.0, 0.0, sigma])
        else:
            p = (L / theta) * np.array([math.cos(phi) * (1 - math.cos(a)), math.sin(phi) * (1 - math.cos(a)),
                                        math.sin(a)])
        R = rot_z(phi) @ rot_y(a) @ rot_z(-phi)
        return R, p

    def cross_sections(self, theta, phi, ds):
        """(R, p, radius) of cross-sections every <= ds m of arc from the base to the tip, in the world frame."""
        R0, p0 = self.base_R.copy(), self.base_p.copy()
        out = []
        for k, (L, r, _) in enumerate(self.segments):
            n = max(2, int(math.ceil(L / ds)) + 1)
            for i in range(n):
                if k > 0 and i == 0:
                    continue
                Rl, pl = self.local(L, theta[k], phi[k], L * i / (n - 1))
                out.append((R0 @ Rl, R0 @ pl + p0, r))
            Rl, pl = self.local(L, theta[k], phi[k], L)
            R0, p0 = R0 @ Rl, R0 @ pl + p0
        return out

    def tip(self, theta, phi):
        R0, p0 = self.base_R.copy(), self.base_p.copy()
        for k, (L, _, _) in enumerate(self.segments):
            Rl, pl = self.local(L, theta[k], phi[k], L)
            R0, p0 = R0 @ Rl, R0 @ pl + p0
        return p0

    def tube_points(self, theta, phi, ds=0.001, rim=64):
        ang = np.linspace(0.0, 2 * math.pi, rim, endpoint=False)
        ring = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=1)
        half = ring[::2] * 0.5
        pts = []
        for R, p, r in self.cross_sections(theta, phi, ds):
            local = np.vstack([ring * r, half * r, np.zeros((1, 3))])
            pts.append(local @ R.T + p)
        return np.vstack(pts)


# --- obstacles ------------------------------------------------------------------------------------------------
SPHERE, BOX, CYLINDER, CAPSULE, CONVEX, COMPOSITE = 0, 1, 2, 3, 4, 5


def pose_matrix(pose):
    o = pose.orientation
    return quat_matrix(o.x, o.y, o.z, o.w), np.array([pose.position.x, pose.position.y, pose.position.z])


def part_sdf(kind, dims, vertices, local):
    """Signed distance of points (N x 3, in the part frame) to one convex part (exact except CONVEX outside the
    hull, where it is the largest face-plane distance: a lower bound, so the check can only be stricter)."""
    if kind == SPHERE:
        return np.linalg.norm(local, axis=1) - dims[0]
    if kind == BOX:
        q = np.abs(local) - 0.5 * np.asarray(dims)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        return outside + np.minimum(np.max(q, axis=1), 0.0)
    if kind == CYLINDER:
        h, r = dims
        d = np.stack([np.linalg.norm(local[:, :2], axis=1) - r, np.abs(local[:, 2]) - 0.5 * h], axis=1)
        return np.minimum(np.max(d, axis=1), 0.0) + np.linalg.norm(np.maximum(d, 0.0), axis=1)
    if kind == CAPSULE:
        h, r = dims
        z = np.clip(local[:, 2], -0.5 * h, 0.5 * h)
        c = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1)
        return np.linalg.norm(local - c, axis=1) - r
    if kind == CONVEX:
        from scipy.spatial import ConvexHull
        v = np.array([[p.x, p.y, p.z] for p in vertices])
        eq = ConvexHull(v).equations  # n . x + d <= 0 inside, n unit
        return np.max(local @ eq[:, :3].T + eq[:, 3], axis=1)
    raise ValueError("unknown shape type %d" % kind)


def obstacle_sdf(ob, points, dt=0.0):
    """Signed distance of world points to obstacle message `ob`, advanced by dt seconds along its twist."""
    R, p = pose_matrix(ob.pose)
    p = p + dt * np.array([ob.twist.linear.x, ob.twist.linear.y, ob.twist.linear.z])
    local = (points - p) @ R
    if ob.type == COMPOSITE:
        best = None
        for part in ob.parts:
            Rp, pp = pose_matrix(part.pose)
            d = part_sdf(part.type, list(part.dimensions), part.vertices, (local - pp) @ Rp)
            best = d if best is None else np.minimum(best, d)
        return best
    return part_sdf(ob.type, list(ob.dimensions), ob.vertices, local)


def min_clearance(robot, theta, phi, obstacles, dt=0.0, ds=0.001, rim=64):
    """(min signed distance [m], obstacle name) of the sampled tube to the obstacle messages."""
    pts = robot.tube_points(theta, phi, ds, rim)
    best, name = float("inf"), ""
    for ob in obstacles:
        d = float(np.min(obstacle_sdf(ob, pts, dt)))
        if d < best:
            best, name = d, ob.name
    return best, name


def package_dir():
    return os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def cr_cli():
    """Path of the built cr_cli (devel space)."""
    from catkin.find_in_workspaces import find_in_workspaces
    found = find_in_workspaces(["libexec"], project="continuum_avoidance", path="cr_cli", first_match_only=True)
    if not found:
        raise RuntimeError("cr_cli not found in the catkin workspaces (build the package first)")
    return found[0]


def scenario_path(name):
    """config/scenarios/NAME.yaml of the package."""
    return os.path.join(package_dir(), "config", "scenarios", name + ".yaml")


def load_scenario(path):
    """A scenario file's YAML (a dict) and its Robot: the robot file it names (relative to the scenario file unless
    absolute, default ../robot.yaml) placed at the scenario's robot_base."""
    with open(path) as f:
        sc = yaml.safe_load(f)
    robot_rel = sc.get("robot", "../robot.yaml")
    robot_file = robot_rel if robot_rel.startswith("/") else os.path.join(os.path.dirname(path), robot_rel)
    return sc, Robot(robot_file, path)
