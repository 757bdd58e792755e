#!/usr/bin/env python3
"""MuJoCo peer of `cargo bench --bench arm`, case move_1rad/rapier.

One settled point-to-point move of 1 rad on each of joints 1-3 of assets/puma562.urdf, back and
forth between the rest pose and rest + 1 rad, driven as src/sim/rapier_arm.rs drives the rapier
multibody (the defaults of `[servo]` and `[motion]`, docs/scenarios.md):

  model:    assets/puma562.urdf loaded UNMODIFIED by MuJoCo's own URDF importer (MjSpec.from_file;
            fixed base, the URDF's inertials and joint limits, fixed joints fused as MuJoCo does
            for URDF). In memory only, on the spec: the wrist joints 4-6 are deleted, which welds
            links 4-6 rigidly at wrist angle 0 (our arm locks them structurally at the model's
            wrist angles, 0 by default, so it has 3 degrees of freedom too), and MuJoCo's
            compiler then fuses links 4-6, gripper and lamp into link 3 (fusestatic, its URDF
            default: 4 bodies where our rapier multibody keeps 9); contacts are off (our arm has
            no colliders); three position actuators are added.
  servos:   joints 1-3, torque = k (target - q) - d qdot, clamped to the peak torques
            (97.6, 186.4, 89.4 N m), k = (2e4, 4e4, 1.5e4) N m/rad, d = 2 sqrt(k I) with
            I = (3, 4, 0.8) kg m^2 (critical damping as ServoConfig::damping); the target is the
            setpoint plus an integral term updated every physics step,
            integral += (setpoint - q) * 25/s * dt, as RapierArm::cycle does.
  rate:     20 ms setpoint cycle, 4 physics steps per cycle (dt = 5 ms). Integrator
            `implicitfast` (the damping implicit: rapier's joint motors are implicit too).
  setpoints: the trapezoidal profile of src/robot/trajectory.rs with max velocity
            (0.95, 0.75, 1.2) rad/s and acceleration (3.0, 2.5, 4.0) rad/s^2, one setpoint per
            cycle k = 1..ceil(duration / 20 ms).
  settle:   after the last setpoint, hold the target; settled when every joint is within 1e-4 rad
            of it and its encoder difference over the last cycle is below 2e-3 rad/s; timeout 3 s.

What is timed is the whole move (planning the setpoints, the cycles and the settle checks), the
median over rounds of moves, as criterion times `move_to` on our side. Our side also checks the
motion against the safety zones before it starts and watches every cycle (the kinematic arm's row
of the same bench, 45 us, is that check); this side does no safety work.

Prints `move_1rad/rapier <nanoseconds per move>` and, on stderr, the cycles per move, the final
error and the share of the time spent inside mj_step. `arm_move.py --steps N` only makes N
physics steps (for instruction counts under valgrind, docs/performance.md).
"""

import math
import os
import sys
import time

import mujoco
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
URDF = os.path.join(ROOT, "assets", "puma562.urdf")

CONTROL_CYCLE = 0.020
SUBSTEPS = 4
STIFFNESS = np.array([2.0e4, 4.0e4, 1.5e4])
INERTIA = np.array([3.0, 4.0, 0.8])
DAMPING = 2.0 * 1.0 * np.sqrt(STIFFNESS * INERTIA)
INTEGRAL_GAIN = 25.0
MAX_TORQUE = np.array([97.6, 186.4, 89.4])
SETTLE_TOLERANCE = 1e-4
SETTLE_SPEED = 2e-3
SETTLE_TIMEOUT = 3.0
MAX_VELOCITY = np.array([0.95, 0.75, 1.2])
MAX_ACCELERATION = np.array([3.0, 2.5, 4.0])
REST = np.array([0.0, math.radians(40.0), math.radians(-170.0)])


def build_model():
    spec = mujoco.MjSpec.from_file(URDF)
    for name in ("joint4", "joint5", "joint6"):
        spec.delete(spec.joint(name))
    spec.option.timestep = CONTROL_CYCLE / SUBSTEPS
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    for k, name in enumerate(("joint1", "joint2", "joint3")):
        a = spec.add_actuator()
        a.name = f"servo{k + 1}"
        a.target = name
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.set_to_position(kp=STIFFNESS[k], kv=DAMPING[k])
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.forcerange = [-MAX_TORQUE[k], MAX_TORQUE[k]]
    return spec.compile()


class Trajectory:
    """The setpoint generator of src/robot/trajectory.rs: one normalised trapezoidal profile."""

    def __init__(self, q0, q1):
        self.q0, self.q1 = q0, q1
        d = np.abs(q1 - q0)
        moving = d > 0.0
        if not moving.any():
            self.duration = 0.0
            return
        rate = float(np.min(MAX_VELOCITY[moving] / d[moving]))
        accel = float(np.min(MAX_ACCELERATION[moving] / d[moving]))
        if rate * rate / accel >= 1.0:
            t = math.sqrt(1.0 / accel)
            self.t_acc, self.duration, self.rate = t, 2.0 * t, accel * t
        else:
            t = rate / accel
            self.t_acc, self.duration, self.rate = t, t + 1.0 / rate, rate
        self.accel = accel

    def cycles(self):
        return math.ceil(self.duration / CONTROL_CYCLE)

    def setpoint(self, k):
        t = k * CONTROL_CYCLE
        if self.duration <= 0.0 or t >= self.duration:
            s = 1.0
        elif t < self.t_acc:
            s = 0.5 * self.accel * t * t
        elif t > self.duration - self.t_acc:
            r = self.duration - t
            s = 1.0 - 0.5 * self.accel * r * r
        else:
            s = 0.5 * self.accel * self.t_acc * self.t_acc + self.rate * (t - self.t_acc)
        return self.q0 + (self.q1 - self.q0) * min(max(s, 0.0), 1.0)


class Arm:
    def __init__(self, start):
        self.m = build_model()
        self.d = mujoco.MjData(self.m)
        self.d.qpos[:3] = start
        mujoco.mj_forward(self.m, self.d)
        self.integral = np.zeros(3)
        self.last_q = start.copy()
        self.dt = self.m.opt.timestep
        self.step_time = 0.0
        self.settle(start)

    def cycle(self, setpoint):
        d, m = self.d, self.m
        self.last_q = d.qpos[:3].copy()
        for _ in range(SUBSTEPS):
            self.integral += (setpoint - d.qpos[:3]) * (INTEGRAL_GAIN * self.dt)
            d.ctrl[:] = setpoint + self.integral
            mujoco.mj_step(m, d)

    def settle(self, target):
        max_cycles = math.ceil(SETTLE_TIMEOUT / CONTROL_CYCLE)
        prev = self.last_q
        for c in range(max_cycles + 1):
            q = self.d.qpos[:3]
            err = np.max(np.abs(q - target))
            speed = np.max(np.abs(q - prev)) / CONTROL_CYCLE
            if err < SETTLE_TOLERANCE and speed < SETTLE_SPEED:
                return c
            if c == max_cycles:
                raise RuntimeError(f"timeout: error {err:.2e} rad, speed {speed:.2e} rad/s")
            prev = q.copy()
            self.cycle(target)
        raise AssertionError("unreachable")

    def move_to(self, target):
        tr = Trajectory(self.d.qpos[:3].copy(), target)
        n = tr.cycles()
        for k in range(1, n + 1):
            self.cycle(tr.setpoint(k))
        return n + self.settle(target)


def bench(rounds=15, moves_per_round=10):
    arm = Arm(REST.copy())
    a, b = REST, REST + 1.0
    flip = False
    cycles = []
    errors = []

    def one():
        nonlocal flip
        t = a if flip else b
        flip = not flip
        cycles.append(arm.move_to(t))
        errors.append(float(np.max(np.abs(arm.d.qpos[:3] - t))))

    for _ in range(4):  # warm-up
        one()
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(moves_per_round):
            one()
        times.append((time.perf_counter() - start) / moves_per_round)
    # The physics alone: the same number of mj_step calls, timed without the Python around them.
    steps = SUBSTEPS * int(np.median(cycles))
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(arm.m, arm.d)
    physics = time.perf_counter() - start
    median = float(np.median(times))
    print(
        f"mujoco {mujoco.__version__}: {np.median(cycles):.0f} cycles per move "
        f"(min {min(cycles)}, max {max(cycles)}), final error at most {max(errors):.1e} rad, "
        f"mj_step {physics / steps * 1e6:.2f} us ({physics / median:.0%} of a move)",
        file=sys.stderr,
    )
    return median * 1e9


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--steps":
        # For instruction counts (docs/performance.md): N physics steps of the servoed arm.
        arm = Arm(REST.copy())
        arm.d.ctrl[:] = REST + 0.3
        for _ in range(int(sys.argv[2])):
            mujoco.mj_step(arm.m, arm.d)
        return
    print(f"move_1rad/rapier {bench():.0f}", flush=True)


if __name__ == "__main__":
    main()
