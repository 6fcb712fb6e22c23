#!/usr/bin/python3
"""rostest node (rviz_screenshot.test): on a running sim, starts rviz with the shipped config under Xvfb (software
OpenGL), grabs the screen with ImageMagick's `import -window root`, and checks that it shows the robot's colour
(disks: blue) and the obstacles' colour (orange), as set in markers.h. Keeps the PNG in
ROS_HOME/test_artifacts/rviz_screenshot.png.
"""
import os
import random
import shutil
import signal
import subprocess
import sys
import time
import unittest

import rospkg
import rospy
import rostest

PKG = "continuum_avoidance"


def classify(png):
    """Counts of (blue robot, orange obstacle, rviz background) pixels."""
    from PIL import Image
    img = Image.open(png).convert("RGB")
    blue = orange = background = 0
    for r, g, b in img.getdata():
        if b > 140 and b > r + 70 and b > g + 30:
            blue += 1
        elif r > 150 and r > b + 90 and 0.2 * r < g < 0.75 * r:
            orange += 1
        elif abs(r - 48) <= 3 and abs(g - 48) <= 3 and abs(b - 48) <= 3:
            background += 1
    return blue, orange, background, img.size[0] * img.size[1]


def start_xvfb():
    """Starts Xvfb on a free display (other agents and tests may hold low numbers) and waits until it answers."""
    for _ in range(10):
        n = random.randint(100, 900)
        if os.path.exists("/tmp/.X%d-lock" % n) or os.path.exists("/tmp/.X11-unix/X%d" % n):
            continue
        display = ":%d" % n
        p = subprocess.Popen(["Xvfb", display, "-screen", "0", "1280x800x24", "+extension", "GLX", "-nolisten", "tcp"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):
            if p.poll() is not None:
                break
            if subprocess.call(["xdpyinfo", "-display", display], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL) == 0:
                return p, display
            time.sleep(0.1)
        if p.poll() is None:
            p.terminate()
            p.wait()
    return None, None


class RvizScreenshot(unittest.TestCase):
    def test_rviz_draws_robot_and_obstacles(self):
        for tool in ("Xvfb", "import", "xdpyinfo"):
            self.assertIsNotNone(shutil.which(tool), "%s is not installed (xvfb, imagemagick)" % tool)
        art = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "test_artifacts")
        os.makedirs(art, exist_ok=True)
        png = os.path.join(art, "rviz_screenshot.png")
        xvfb, display = start_xvfb()
        self.assertIsNotNone(xvfb, "could not start Xvfb on a free display")
        env = dict(os.environ, DISPLAY=display, LIBGL_ALWAYS_SOFTWARE="1")
        cfg = os.path.join(rospkg.RosPack().get_path(PKG), "rviz", "continuum.rviz")
        log = open(os.path.join(art, "rviz_screenshot_rviz.log"), "w")
        rviz = subprocess.Popen(["rosrun", "rviz", "rviz", "-d", cfg, "__name:=rviz_under_test"], env=env,
                                stdout=log, stderr=subprocess.STDOUT, preexec_fn=os.setsid)
        try:
            best = None
            deadline = time.time() + 90.0
            time.sleep(15.0)
            while time.time() < deadline:
                self.assertIsNone(rviz.poll(), "rviz exited (code %s), see %s" % (rviz.returncode, log.name))
                subprocess.check_call(["import", "-display", display, "-window", "root", png], env=env)
                counts = classify(png)
                best = counts
                if counts[0] > 300 and counts[1] > 300:
                    break
                time.sleep(5.0)
            blue, orange, background, total = best
            print("screenshot %s: %d robot-blue, %d obstacle-orange, %d background pixels of %d" %
                  (png, blue, orange, background, total))
            self.assertGreater(background, 0.2 * total, "the screen does not show rviz's background (not rendered?)")
            self.assertGreater(blue, 300, "the robot's colour is not on the screenshot")
            self.assertGreater(orange, 300, "the obstacles' colour is not on the screenshot")
        finally:
            if rviz.poll() is None:
                os.killpg(rviz.pid, signal.SIGINT)
                try:
                    rviz.wait(10)
                except subprocess.TimeoutExpired:
                    os.killpg(rviz.pid, signal.SIGKILL)
            xvfb.terminate()
            xvfb.wait()
            log.close()


if __name__ == "__main__":
    rospy.init_node("rviz_screenshot")
    rostest.rosrun(PKG, "rviz_screenshot", RvizScreenshot, sys.argv)
