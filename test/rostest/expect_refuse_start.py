#!/usr/bin/python3
"""rostest node: starts a node with a bad parameter file and asserts that it refuses to start: it exits with a
non-zero code within `timeout` seconds and its error output names the bad parameter.

Private parameters: node (executable of continuum_avoidance), params (YAML file of bad parameters, loaded into the
started node's private namespace; the placeholders ROBOT_FILE and BAD_SCENE become config/robot.yaml and
test/data/bad_scene.yaml of the package), expect (comma-separated substrings that the error output must contain),
timeout (s, default 20).
"""
import os
import subprocess
import sys
import unittest

import rospy
import rospkg
import rostest
import tempfile

PKG = "continuum_avoidance"


class RefuseStart(unittest.TestCase):
    def test_refuses_to_start(self):
        node = rospy.get_param("~node")
        params = rospy.get_param("~params")
        expect = [e.strip() for e in rospy.get_param("~expect").split(",") if e.strip()]
        timeout = float(rospy.get_param("~timeout", 20.0))
        name = "bad_" + node
        pkg_dir = rospkg.RosPack().get_path(PKG)
        with open(params) as f:
            text = f.read().replace("ROBOT_FILE", os.path.join(pkg_dir, "config", "robot.yaml"))
            text = text.replace("BAD_SCENE", os.path.join(pkg_dir, "test", "data", "bad_scene.yaml"))
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
            f.write(text)
        subprocess.check_call(["rosparam", "load", f.name, "/" + name])
        env = dict(os.environ)
        env["ROSCONSOLE_FORMAT"] = "[${severity}] ${message}"
        p = subprocess.Popen(["rosrun", PKG, node, "__name:=" + name], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, env=env)
        try:
            out, _ = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            out, _ = p.communicate()
            self.fail("%s did not exit within %.0f s with the bad parameters of %s; output:\n%s" %
                      (node, timeout, params, out.decode(errors="replace")))
        text = out.decode(errors="replace")
        print(text)
        self.assertNotEqual(p.returncode, 0, "%s started with bad parameters (exit code 0)" % node)
        for e in expect:
            self.assertIn(e, text, "the error output does not name '%s':\n%s" % (e, text))


if __name__ == "__main__":
    rospy.init_node("expect_refuse_start")
    rostest.rosrun(PKG, "expect_refuse_start", RefuseStart, sys.argv)
