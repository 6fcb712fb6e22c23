#!/usr/bin/env python3
"""Summarises the JUnit XML files of a catkin test run: one line per suite, the failures in full, and a closing
'N passed, N failed' line. Exits 1 on any failure or error, or when no test ran at all."""
import glob
import os
import sys
import xml.etree.ElementTree as ET


def main(results_dir):
    files = sorted(glob.glob(os.path.join(results_dir, "**", "*.xml"), recursive=True))
    passed = failed = skipped = 0
    failures = []
    for f in files:
        try:
            root = ET.parse(f).getroot()
        except ET.ParseError as e:
            failed += 1
            failures.append("%s: unreadable result file (%s)" % (f, e))
            continue
        suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
        if root.tag == "testsuites" and not suites:
            suites = [root]
        n_file = 0
        for suite in suites:
            for case in suite.iter("testcase"):
                n_file += 1
                name = "%s.%s" % (case.get("classname", "?"), case.get("name", "?"))
                bad = case.find("failure")
                if bad is None:
                    bad = case.find("error")
                if bad is not None:
                    failed += 1
                    failures.append("%s (%s):\n    %s" % (name, os.path.basename(f),
                                                          (bad.get("message") or bad.text or "").strip()[:2000]))
                elif case.find("skipped") is not None or case.get("status") == "notrun":
                    skipped += 1
                else:
                    passed += 1
        print("  %-60s %d cases" % (os.path.relpath(f, results_dir), n_file))
    if failures:
        print("\nFAILURES:")
        for x in failures:
            print("  " + x)
    print("")
    print("%d passed, %d failed, %d skipped" % (passed, failed, skipped))
    if passed + failed == 0:
        print("no test ran", file=sys.stderr)
        return 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "build/test_results"))
