#!/usr/bin/env python3
"""A minimal robot for goalbabble's line protocol (version 1), Python standard library only.

goalbabble drives it with
    goalbabble run --robot 'exec:python3 examples/robot.py'          (stdin/stdout)
or, started with --listen HOST:PORT,
    goalbabble run --robot tcp://HOST:PORT

Adapt it to a real arm by replacing `move_and_observe` (and the joint names and limits): command
the joints (e.g. a MoveIt move_group `go(q)` or a joint trajectory), wait until the arm has
settled, and return the end-effector position you observe (camera, motion capture, or the robot's
own forward kinematics), in metres. Return None to refuse a command (self-collision, planning
failure); raise an exception to report a failure. Nothing here may print to stdout except the
protocol: log to stderr.

This example simulates the paper's planar 10R arm (goalbabble's `planar10` preset): 10 links of
0.1 m pointing up at q = 0, joint limits ±pi/2.
"""
import json
import math
import socket
import sys

NAME = "python-planar10"
JOINTS = ["q%d" % i for i in range(1, 11)]
Q_MIN = [-math.pi / 2] * 10
Q_MAX = [math.pi / 2] * 10
N = 2  # task dimensions of the observed position


def move_and_observe(q):
    """Move to q (already within the limits) and return the observed position, or None to refuse."""
    x, y, phi = 0.0, 0.0, math.pi / 2
    for qi in q:
        phi += qi
        x += 0.1 * math.cos(phi)
        y += 0.1 * math.sin(phi)
    return [x, y]


def serve(lines, send):
    send({"type": "hello", "protocol": "goalbabble-robot", "version": 1, "name": NAME,
          "joints": JOINTS, "q_min": Q_MIN, "q_max": Q_MAX, "n": N})
    for line in lines:
        if not line.strip():
            continue
        try:
            msg = json.loads(line)
        except ValueError as e:
            send({"type": "failed", "id": 0, "reason": "malformed command: %s" % e})
            continue
        kind = msg.get("type")
        if kind == "bye":
            return
        if kind != "execute":
            send({"type": "failed", "id": 0, "reason": "unknown command type %r" % kind})
            continue
        cid, q = msg.get("id", 0), msg.get("q", [])
        if len(q) != len(JOINTS):
            send({"type": "failed", "id": cid, "reason": "expected %d joint values" % len(JOINTS)})
            continue
        q = [min(max(v, lo), hi) for v, lo, hi in zip(q, Q_MIN, Q_MAX)]
        try:
            x = move_and_observe(q)
        except Exception as e:  # report the failure, keep serving
            send({"type": "failed", "id": cid, "reason": str(e)})
            continue
        if x is None:
            send({"type": "refused", "id": cid, "reason": "refused by the robot"})
        else:
            send({"type": "observed", "id": cid, "x": x})


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--listen":
        host, port = sys.argv[2].rsplit(":", 1)
        srv = socket.create_server((host, int(port)))
        print("listening on %s:%d" % srv.getsockname()[:2], file=sys.stderr, flush=True)
        while True:
            conn, _ = srv.accept()
            with conn, conn.makefile("r", encoding="utf-8") as r, conn.makefile("w", encoding="utf-8") as w:
                def send(m):
                    w.write(json.dumps(m) + "\n")
                    w.flush()
                try:
                    serve(r, send)
                except OSError as e:
                    print("connection ended: %s" % e, file=sys.stderr)
    else:
        def send(m):
            sys.stdout.write(json.dumps(m) + "\n")
            sys.stdout.flush()
        serve(sys.stdin, send)


if __name__ == "__main__":
    main()
