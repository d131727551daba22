"""A scripted CartPole teacher: push towards where the pole falls (a linear rule)."""

import numpy as np

GAINS = np.array([0.05, 0.3, 1.0, 0.6])  # x, x_dot, theta, theta_dot


class _Balance:
    def start(self, args):
        return self

    def step(self, cnt, prev, ret):
        if cnt == 0:
            return ("Observe", ())
        return ("Push", ("right" if float(GAINS @ np.asarray(ret)) > 0 else "left",))


class BalanceTeacher:
    def __init__(self, robot, seed=None, **options):
        self.robot = robot

    def body(self, skill):
        return _Balance() if skill == "Balance" else None
