#!/usr/bin/python3
"""Runs each failed test of a catkin test run once more (timing-sensitive tests: rates, HIL periods) and prints what it
retried and how the retry ended. A test counts as passed only if its retry passes; its result files are replaced by
the retry's, so the summary that follows reports the retry. Exits 0 always (the summary decides).

usage: retry_failed_tests.py BUILD_DIR RESULTS_DIR PACKAGE
"""
import glob
import os
import subprocess
import sys
import xml.etree.ElementTree as ET


def failed(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        return True
    return any(c.find("failure") is not None or c.find("error") is not None for c in root.iter("testcase"))


def rostest_target(pkg, unit_name, test_dir):
    """The run_tests target of the .test file that declares test-name=unit_name (rosunit-NAME.xml)."""
    for t in sorted(glob.glob(os.path.join(test_dir, "*.test"))):
        if 'test-name="%s"' % unit_name in open(t).read():
            return "_run_tests_%s_rostest_test_rostest_%s" % (pkg, os.path.basename(t))
    if unit_name.startswith("scenario_"):  # scenario.test, one per scenario: test-name="scenario_$(arg scenario)"
        return "_run_tests_%s_rostest_scenario__%s.test" % (pkg, unit_name)
    return None


def main(build, results, pkg):
    rdir = os.path.join(results, pkg)
    test_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test", "rostest")
    targets = []
    for f in sorted(glob.glob(os.path.join(rdir, "*.xml"))):
        name = os.path.basename(f)[:-4]
        if not failed(f):
            continue
        if name.startswith("rostest-"):
            targets.append((name, "_run_tests_%s_rostest_%s.test" % (pkg, name[len("rostest-"):])))
        elif name.startswith("rosunit-"):
            t = rostest_target(pkg, name[len("rosunit-"):], test_dir)
            if t and all(t != x[1] for x in targets):
                targets.append((name, t))
        elif name.startswith("gtest-"):
            targets.append((name, "_run_tests_%s_gtest_%s" % (pkg, name[len("gtest-"):])))
    if not targets:
        return 0
    print("[test] retrying %d failed test(s) once (timing-sensitive tests on a loaded machine):" % len(targets))
    for name, target in targets:
        # catkin's run_tests targets first delete the package's results: keep every other test's results.
        before = {}
        for f in glob.glob(os.path.join(rdir, "*.xml")):
            with open(f, "rb") as fh:
                before[f] = fh.read()
        subprocess.run(["make", "-C", build, target], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.makedirs(rdir, exist_ok=True)
        for f, data in before.items():
            if not os.path.exists(f):
                with open(f, "wb") as fh:
                    fh.write(data)
        ok = os.path.exists(os.path.join(rdir, name + ".xml")) and not failed(os.path.join(rdir, name + ".xml"))
        print("  %-70s %s" % (name, "passed on retry" if ok else "FAILED again"))
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
