#!/usr/bin/python3
"""Unit tests of studies/delay_model.py (docs/stability.md) against hand-checked numbers:

- the schedule: beta = 1 / (2 + k T), T = (n - 1) h;
- the leader-tail characteristic equation at s = 0 and its roots for n = 2 with the
  schedule: g = 0, so char(s) = (s + k beta + k/2 + k^2 beta h / 2)(s + k/2) and, since
  k beta (1 + k h / 2) = k/2, the roots are exactly -k and -k/2 (rightmost: -k/2);
- the one-step map of the coupled law for one robot (the tail alone behind robot 0 at
  rest): x' = (1 - k dt) x, v' = -k x, eigenvalues 1 - k dt and 0.

  /usr/bin/python3 tests/studies/delay_model_test.py
"""
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "studies"))
import delay_model as m  # noqa: E402


class Schedule(unittest.TestCase):
    def test_beta(self):
        self.assertAlmostEqual(m.scheduled_beta(1.0, 50, 0.06), 1.0 / 4.94, places=14)
        self.assertAlmostEqual(m.scheduled_beta(2.0, 10, 0.03), 1.0 / 2.54, places=14)
        self.assertAlmostEqual(m.scheduled_beta(1.0, 1, 0.5), 0.5, places=14)


class LeaderTail(unittest.TestCase):
    def test_char_at_zero(self):
        # k = 1, n = 3, h = 0.1: T = 0.2, Phi(0) = h (n - 1) = 0.2; beta = 1 (fixed):
        # a = 1.5, b = 0.5, g = 0.5 - 1.1 = -0.6: char(0) = (1.5 + 0.1) 0.5 + 0.5 0.6 = 1.1.
        self.assertAlmostEqual(complex(m.end_char(0.0, 1.0, 1.0, 3, 0.1)).real, 1.1, places=12)

    def test_scheduled_two_robots_roots(self):
        k, h = 1.0, 0.03
        beta = m.scheduled_beta(k, 2, h)
        self.assertAlmostEqual(abs(m.end_char(-k, k, beta, 2, h)), 0.0, places=12)
        self.assertAlmostEqual(abs(m.end_char(-k / 2, k, beta, 2, h)), 0.0, places=12)
        self.assertAlmostEqual(m.rightmost_root(k, beta, 2, h), -k / 2, places=8)


class CoupledMap(unittest.TestCase):
    def test_one_robot(self):
        A = m.coupled_matrix(1, q=5.0, k=1.0, dt=0.01)
        np.testing.assert_allclose(A, [[0.99, 0.0], [-1.0, 0.0]], atol=1e-14)


if __name__ == "__main__":
    unittest.main()
