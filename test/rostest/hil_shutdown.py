#!/usr/bin/python3
"""rostest node (hil_shutdown.test): starts motor_driver_node (its parameters are on the server), lets the controller
move robot_sim's motors, sends SIGINT, and checks that the device was disabled with zero targets by the driver's own
stop (its watchdog did not trip) and that the node exited with code 0."""
import math
import signal
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest

from continuum_avoidance.msg import Configuration, DeviceSimState, MotorDriverState

PKG = "continuum_avoidance"


class Shutdown(unittest.TestCase):
    def test_sigint_sends_stop_and_closes(self):
        rospy.init_node("hil_shutdown")
        lock = threading.Lock()
        st = {}

        def keep(name):
            def cb(m):
                with lock:
                    st[name] = m
            return cb
        rospy.Subscriber("robot_sim/state", DeviceSimState, keep("device"), queue_size=10)
        rospy.Subscriber("driver_state", MotorDriverState, keep("driver"), queue_size=10)
        pub = rospy.Publisher("setpoint", Configuration, queue_size=10)
        stop = threading.Event()

        def publish():
            t0 = time.time()
            while not stop.is_set():
                s = 0.1 * math.sin(math.pi * (time.time() - t0))
                pub.publish(Configuration(theta=[0.3 + s, 0.3 + s, 0.3 + s], phi=[0.2, 0.0, -0.2]))
                time.sleep(0.01)
        threading.Thread(target=publish, daemon=True).start()
        p = subprocess.Popen(["rosrun", PKG, "motor_driver_node", "__name:=motor_driver_node"])

        def get(name):
            with lock:
                return st.get(name)

        def wait(pred, timeout, what):
            end = time.time() + timeout
            while time.time() < end:
                if pred():
                    return
                time.sleep(0.01)
            self.fail("timeout waiting for " + what)
        try:
            wait(lambda: get("driver") is not None and get("driver").state == MotorDriverState.ENABLED, 15, "ENABLED")
            wait(lambda: get("device") is not None and get("device").enabled and
                 max(abs(v) for v in get("device").motor_targets) > 0.05, 5, "the motors moving")
            p.send_signal(signal.SIGINT)
            rc = p.wait(timeout=10)
        finally:
            if p.poll() is None:
                p.kill()
            stop.set()
        t_exit = time.time()
        wait(lambda: get("device").header.stamp.to_sec() > t_exit + 0.02, 2, "a device state after the exit")
        dev = get("device")
        print("shutdown: exit code %d; device enabled %s, targets max %.3f, watchdog tripped %s" % (
            rc, dev.enabled, max(abs(v) for v in dev.motor_targets), dev.watchdog_tripped))
        self.assertEqual(rc, 0)
        self.assertFalse(dev.enabled, "the device is still enabled after the driver's shutdown")
        self.assertEqual(max(abs(v) for v in dev.motor_targets), 0.0)
        self.assertFalse(dev.watchdog_tripped, "the device stopped on its watchdog, not on the driver's stop")


if __name__ == "__main__":
    rostest.rosrun(PKG, "hil_shutdown", Shutdown, sys.argv)
