"""A 10-link planar arm in plain numpy learns to reach: goalbabble proposes, numpy executes."""
import numpy as np
import goalbabble as gb

links = np.full(10, 0.1)  # ten links of 0.1 m, stretched upwards at q = 0


def arm(q):  # the robot: joint angles (rad) -> hand position (m)
    phi = np.pi / 2 + np.cumsum(q)
    return [links @ np.cos(phi), links @ np.sin(phi)]


b = gb.GoalBabbler("planar10")  # the preset's goals, limits and home fit this arm
b.babble(arm, 10_000)
targets = b.targets("test")
errors = [np.hypot(*(arm(q) - t)) for q, t in zip(b.inverse(targets), targets)]
print(f"{b.samples} samples, test RMSE {1000 * np.sqrt(np.mean(np.square(errors))):.1f} mm")
