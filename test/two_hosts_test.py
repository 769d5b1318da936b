#!/usr/bin/python3
"""two_hosts.test: the camera host apart from the processing host, on this machine (test/scripts/two_hosts.sh:
two network namespaces joined by a veth pair). The model built with the bag played in the camera namespace
and the stages and master in the processing namespace equals the single-host model; the bytes the stream
needs on the veth are printed. Skipped, with the reason, without root or ip netns."""
import os
import subprocess
import tempfile
import unittest

import rostest


class TwoHosts(unittest.TestCase):
    def test_two_host_model_equals_the_single_host_model(self):
        script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scripts", "two_hosts.sh")
        work = tempfile.mkdtemp(prefix="kinect3d_two_hosts_")
        try:
            run = subprocess.run(["bash", script, work, "12"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                 text=True, timeout=900)
        except subprocess.TimeoutExpired as e:
            self.fail("two_hosts.sh did not finish in 900 s: %s" % (e.output or "")[-3000:])
        print(run.stdout)
        if run.returncode == 77:
            self.skipTest(run.stdout.strip().splitlines()[-1])
        self.assertEqual(run.returncode, 0, "two_hosts.sh failed (logs in %s):\n%s" % (work, run.stdout[-4000:]))
        self.assertIn("PASS", run.stdout)


if __name__ == "__main__":
    rostest.rosrun("kinect3d", "two_hosts", TwoHosts)
