"""The advice of a skill that does not validate: more demonstrations, or not."""

from __future__ import annotations

import hsl


def _learn(tmp_path, error: float, n: int = 8):
    program = hsl.load_program("programs/examples/reach.hsl")
    robot = hsl.open_robot("toy")
    for seed in range(n):
        ep = hsl.run_episode(program, "reach", robot, seed=seed, teacher="oracle",
                             teacher_options={"error": error})
        hsl.save_episode(tmp_path, program, ep, "oracle")
    return hsl.learn_skills(program, hsl.load_demos(tmp_path, program)).reports["Step"]


def test_the_teachers_noise_beyond_the_tolerance_is_not_a_lack_of_demonstrations(tmp_path):
    report = _learn(tmp_path, error=0.05)  # 5 cm of noise on Move, tolerance 1 cm
    assert not report.validated
    assert "more of them will not help" in report.reason
    assert "needs more demonstrations" not in report.reason


def test_too_few_demonstrations_still_says_so(tmp_path):
    report = _learn(tmp_path, error=0.0, n=1)
    assert not report.validated and "will not help" not in report.reason
