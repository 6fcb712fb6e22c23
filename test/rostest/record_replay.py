#!/usr/bin/python3
"""rostest node (record_replay.test): records a short sim run (sim.launch record:=true, on its own master), replays
the bag with replay.launch (use_sim_time, --clock, on another master) while recording the regenerated frames and
clearances, and checks that the replayed frames (tf of kinematics_node) and clearances equal the recorded ones,
message by message (matched by stamp). Keeps the bags in ROS_HOME/test_artifacts/.
"""
import os
import signal
import socket
import subprocess
import sys
import time
import unittest

import rosbag
import rospy
import rostest

PKG = "continuum_avoidance"


def free_port():
    s = socket.socket()
    s.bind(("localhost", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def launch(args, port, log):
    env = dict(os.environ)
    env["ROS_MASTER_URI"] = "http://localhost:%d" % port
    env.pop("ROS_IP", None)
    return subprocess.Popen(["roslaunch", "-p", str(port)] + args, env=env, stdout=log, stderr=subprocess.STDOUT,
                            preexec_fn=os.setsid)


def stop(p, timeout=20.0):
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGINT)
        try:
            p.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def read(bag, topics):
    out = {t: [] for t in topics}
    with rosbag.Bag(bag) as b:
        for topic, msg, _ in b.read_messages(topics=topics):
            out[topic].append(msg)
    return out


class RecordReplay(unittest.TestCase):
    def test_replay_equals_record(self):
        home = os.environ.get("ROS_HOME", "/tmp")
        art = os.path.join(home, "test_artifacts")
        os.makedirs(art, exist_ok=True)
        b1, b2 = os.path.join(art, "record_replay_sim.bag"), os.path.join(art, "record_replay_replayed.bag")
        for f in (b1, b2):
            if os.path.exists(f):
                os.remove(f)
        log = open(os.path.join(art, "record_replay.log"), "w")
        p1 = free_port()
        sim = launch(["continuum_avoidance", "sim.launch", "rviz:=false", "record:=true", "bag:=" + b1,
                      "scenario:=sim2a_multiple_obstacles", "loop:=true"], p1, log)
        time.sleep(14.0)
        stop(sim)
        self.assertTrue(os.path.exists(b1), "the sim did not write %s (see %s)" % (b1, log.name))
        rec = read(b1, ["/tf", "/clearances", "/measured_configuration", "/obstacles"])
        self.assertGreater(len(rec["/measured_configuration"]), 300, "too short a recording")
        self.assertGreater(len(rec["/clearances"]), 300)

        p2 = free_port()
        env = dict(os.environ)
        env["ROS_MASTER_URI"] = "http://localhost:%d" % p2
        rep = launch(["continuum_avoidance", "replay.launch", "rviz:=false", "bag:=" + b1, "start_delay:=3.0",
                      "scenario:=sim2a_multiple_obstacles"], p2,
                     log)
        time.sleep(2.0)
        recorder = subprocess.Popen(["rosbag", "record", "-O", b2, "/tf", "/clearances", "__name:=test_recorder"],
                                    env=env, stdout=log, stderr=subprocess.STDOUT, preexec_fn=os.setsid)
        with rosbag.Bag(b1) as b:
            duration = b.get_end_time() - b.get_start_time()
        time.sleep(duration + 5.0)
        stop(recorder)
        stop(rep)
        log.close()
        self.assertTrue(os.path.exists(b2), "the replay recording %s is missing" % b2)
        new = read(b2, ["/tf", "/clearances"])

        def tf_index(msgs):
            idx = {}
            for m in msgs:
                for t in m.transforms:
                    if t.child_frame_id.startswith("cr_"):
                        idx[(t.child_frame_id, t.header.stamp.to_nsec())] = t.transform
            return idx
        a, b = tf_index(rec["/tf"]), tf_index(new["/tf"])
        common = set(a) & set(b)
        print("tf: %d recorded, %d replayed, %d matched" % (len(a), len(b), len(common)))
        self.assertGreater(len(common), 0.8 * len(a), "too few replayed frames match recorded stamps")
        worst = 0.0
        for k in common:
            x, y = a[k], b[k]
            worst = max(worst, abs(x.translation.x - y.translation.x), abs(x.translation.y - y.translation.y),
                        abs(x.translation.z - y.translation.z), abs(x.rotation.x - y.rotation.x),
                        abs(x.rotation.y - y.rotation.y), abs(x.rotation.z - y.rotation.z),
                        abs(x.rotation.w - y.rotation.w))
        print("tf: max difference %.3g" % worst)
        self.assertLess(worst, 1e-9)

        ca = {m.header.stamp.to_nsec(): m for m in rec["/clearances"]}
        cb = {m.header.stamp.to_nsec(): m for m in new["/clearances"]}
        common = set(ca) & set(cb)
        print("clearances: %d recorded, %d replayed, %d matched" % (len(ca), len(cb), len(common)))
        self.assertGreater(len(common), 0.8 * len(ca))
        worst = 0.0
        for k in common:
            x, y = ca[k], cb[k]
            self.assertEqual(len(x.clearances), len(y.clearances))
            worst = max(worst, abs(x.min_distance - y.min_distance))
            for p, q in zip(x.clearances, y.clearances):
                self.assertEqual((p.obstacle, p.piece, p.part, p.culled), (q.obstacle, q.piece, q.part, q.culled))
                worst = max(worst, abs(p.distance - q.distance))
        print("clearances: max difference %.3g m" % worst)
        # GJK warm-starts from the previous query, so a distance depends on the history at the level of the core's
        # stated accuracy (1e-6 m); the frames are a pure function of the configuration and must be exact.
        self.assertLess(worst, 1e-6)


if __name__ == "__main__":
    rospy.init_node("record_replay")
    rostest.rosrun(PKG, "record_replay", RecordReplay, sys.argv)
