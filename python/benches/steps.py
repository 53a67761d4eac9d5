"""Python-driven babbling against the Rust loop: `python python/benches/steps.py` (after `pip install
./python`). Prints steps per second of `GoalBabbler.step` with a trivial Python robot (the 10R
arm's forward kinematics in plain Python), of `next_command`/`observe` called by hand, of the
robot alone, and of the Rust loop (`goalbabble.run`, the same preset, no Python per sample)."""
import math
import statistics
import time

import goalbabble as gb

LINKS = [0.1] * 10


def arm(q):
    px = py = 0.0
    phi = math.pi / 2
    for l, qi in zip(LINKS, q):
        phi += qi
        px += l * math.cos(phi)
        py += l * math.sin(phi)
    return [px, py]


def rate(f, samples, rounds=5):
    """Median samples per second over `rounds` rounds of `f(samples)`."""
    out = []
    for _ in range(rounds):
        t = time.perf_counter()
        f(samples)
        out.append(samples / (time.perf_counter() - t))
    return statistics.median(out)


def stepped(samples):
    b = gb.GoalBabbler("planar10", replay__enabled=False)
    for _ in range(samples):
        b.step(arm)


def by_hand(samples):
    b = gb.GoalBabbler("planar10", replay__enabled=False)
    for _ in range(samples):
        q = b.next_command()
        b.observe(arm(q))


def robot_only(samples):
    q = [0.1] * 10
    for _ in range(samples):
        arm(q)


def rust_loop(samples):
    gb.run("planar10", replay__enabled=False, schedule__epochs=samples // 100)


if __name__ == "__main__":
    n = 20_000
    figures = {
        "GoalBabbler.step(python robot)": rate(stepped, n),
        "next_command + observe by hand": rate(by_hand, n),
        "the python robot alone": rate(robot_only, n),
        "goalbabble.run (Rust loop, validation every epoch)": rate(rust_loop, n),
    }
    for k, v in figures.items():
        print(f"{k:52s} {v:12,.0f} samples/s  ({1e6 / v:6.2f} µs per sample)")
    us = {k: 1e6 / v for k, v in figures.items()}
    cross = us["GoalBabbler.step(python robot)"] - us["goalbabble.run (Rust loop, validation every epoch)"] - us["the python robot alone"]
    print(f"crossing into Python and back per sample (step - Rust loop - robot): {cross:.2f} µs")
