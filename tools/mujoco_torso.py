"""The torso tracking task in MuJoCo and in primimit (both engines), in one process.

Runs the MJCF that ``cargo bench --bench sim`` writes (the same tree, masses, inertias,
ranges and passive damping as ``rust/sim/model.rs``) through the circle task of issue 4 with
the same control law written in Python with NumPy: each hand follows a circle of radius
0.15 m at 0.5 Hz in the frontal plane, 10 s, 1 ms steps. Prints raw ``mj_step`` speed, the
speed with the Python controller in the loop, hand RMS after the first second and max
torque; then the same task through ``primimit.actuate`` with each engine and the ratios.
Gravity compensation uses MuJoCo's ``qfrc_bias`` (gravity and Coriolis), a slight
advantage over the Rust law's gravity-only term.

Usage: ``python tools/mujoco_torso.py [PATH_TO_MJCF]`` (needs ``pip install mujoco``;
default path: the system temp directory's ``primimit_torso.xml``).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

try:
    import mujoco
except ImportError:  # pragma: no cover - optional comparison
    sys.exit("mujoco is not installed: pip install mujoco")

FPS = 30.0
DT_S = 0.001
DURATION_S = 10.0
ARM_BASE = (6, 13)
K, B = 2000.0, 80.0  # hand stiffness N/m, damping N s/m (the Rust defaults)
ARM_K = np.array([20.0] * 4 + [5.0] * 3)  # null-space posture, N m/rad
ARM_D = np.array([2.0] * 4 + [0.2] * 3)  # N m s/rad
ARM_POSTURE = np.array([np.pi / 2, 0.0, 0.0, np.pi / 2, 0.0, 0.0, 0.0])
WAIST_KD, NECK_KD = (600.0, 60.0), (40.0, 2.0)
LAMBDA2 = 0.02**2


def home_pose(nq: int) -> np.ndarray:
    q = np.zeros(nq)
    for b in ARM_BASE:
        q[b], q[b + 1], q[b + 3] = 0.35, 0.35, 1.2
    return q


def circle_via(shoulder: np.ndarray, n: int) -> np.ndarray:
    phase = 2 * np.pi * 0.5 * np.arange(n) / FPS
    c = shoulder + np.array([0.35, 0.0, -0.15])
    return np.stack(
        [np.full(n, c[0]), c[1] + 0.15 * np.cos(phase), c[2] + 0.15 * np.sin(phase)], 1
    )


def hermite(p: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Catmull-Rom cubic Hermite through the via-points, as rust/sim/targets.rs."""
    n = len(p)
    s = t * FPS
    if s >= n - 1:
        return p[-1], np.zeros(3)
    i = min(int(s), n - 2)
    u = s - i
    m0 = p[1] - p[0] if i == 0 else 0.5 * (p[i + 1] - p[i - 1])
    m1 = p[-1] - p[-2] if i + 1 == n - 1 else 0.5 * (p[i + 2] - p[i])
    u2, u3 = u * u, u * u * u
    x = (
        (2 * u3 - 3 * u2 + 1) * p[i]
        + (u3 - 2 * u2 + u) * m0
        + (-2 * u3 + 3 * u2) * p[i + 1]
        + (u3 - u2) * m1
    )
    dx = (
        (6 * u2 - 6 * u) * p[i]
        + (3 * u2 - 4 * u + 1) * m0
        + (-6 * u2 + 6 * u) * p[i + 1]
        + (3 * u2 - 2 * u) * m1
    )
    return x, dx * FPS


def main(path: Path) -> None:
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    n_steps = round(DURATION_S / DT_S)

    data.qpos[:] = home_pose(model.nq)
    t0 = time.perf_counter()
    for _ in range(n_steps):
        mujoco.mj_step(model, data)
    raw = n_steps / (time.perf_counter() - t0)

    mujoco.mj_resetData(model, data)
    data.qpos[:] = home_pose(model.nq)
    mujoco.mj_forward(model, data)
    sites = [model.site("left_hand").id, model.site("right_hand").id]
    shoulders = [
        data.xpos[model.body(f"{s}_shoulder_abduction").id].copy() for s in ("left", "right")
    ]
    n_frames = round(DURATION_S * FPS) + 1
    via = [circle_via(s, n_frames) for s in shoulders]
    limits = model.actuator_ctrlrange[:, 1].copy()
    jacp = np.zeros((3, model.nv))
    sq_err = np.zeros(2)
    n_err = 0
    max_tau = np.zeros(model.nu)
    t0 = time.perf_counter()
    for k in range(n_steps):
        t = k * DT_S
        q, qd = data.qpos, data.qvel
        tau = data.qfrc_bias.copy()
        for side, sid in enumerate(sites):
            xd, vd = hermite(via[side], t)
            x = data.site_xpos[sid]
            mujoco.mj_jacSite(model, data, jacp, None, sid)
            v = jacp @ qd
            force = K * (xd - x) + B * (vd - v)
            b = ARM_BASE[side]
            jac = jacp[:, b : b + 7]
            posture = ARM_K * (ARM_POSTURE - q[b : b + 7]) - ARM_D * qd[b : b + 7]
            y = np.linalg.solve(jac @ jac.T + LAMBDA2 * np.eye(3), jac @ posture)
            tau[b : b + 7] += jac.T @ force + posture - jac.T @ y
            if t >= 1.0:
                sq_err[side] += float((x - xd) @ (x - xd))
        if t >= 1.0:
            n_err += 1
        for base, (kp, kd) in ((0, WAIST_KD), (3, NECK_KD)):
            tau[base : base + 3] += -kp * q[base : base + 3] - kd * qd[base : base + 3]
        np.clip(tau, -limits, limits, out=tau)
        np.maximum(max_tau, np.abs(tau), out=max_tau)
        data.ctrl[:] = tau
        mujoco.mj_step(model, data)
    ctl = n_steps / (time.perf_counter() - t0)
    rms = np.sqrt(sq_err / max(n_err, 1))
    print(f"mujoco {mujoco.__version__}, same torso and task, dt = 1 ms, 10 s")
    print(f"  raw mj_step: {raw:.0f} steps/s")
    print(f"  with the law in Python/NumPy: {ctl:.0f} steps/s")
    print(f"  hand RMS after 1 s: left {rms[0] * 1e3:.2f} mm, right {rms[1] * 1e3:.2f} mm")
    print(f"  max |torque|: {max_tau.max():.2f} N m")
    primimit_rates = primimit_task()
    for engine, rate in primimit_rates.items():
        print(
            f"  primimit {engine} / mujoco with the Python law: {rate / ctl:.1f}x; "
            f"/ raw mj_step: {rate / raw:.2f}x"
        )


def primimit_task(runs: int = 5) -> dict[str, float]:
    """The same task through ``primimit.actuate`` (Rust rollout), both engines, this process."""
    import primimit

    rates = {}
    for engine in ("rapier", "articulated"):
        torso = primimit.Torso(engine=engine)
        shoulders = torso.shoulder_positions()
        n_frames = round(DURATION_S * FPS) + 1
        via = {arm: circle_via(shoulders[arm], n_frames) for arm in ("left", "right")}
        times = []
        for _ in range(runs):
            t0 = time.perf_counter()
            out = primimit.actuate(via, fps=FPS, torso=torso, rms_after_s=1.0, record="none")
            times.append(time.perf_counter() - t0)
        rate = out.n_steps / float(np.median(times))
        rms = out.tracking_rms
        print(
            f"primimit {engine} (primimit.actuate, median of {runs}): {rate:.0f} steps/s, "
            f"hand RMS after 1 s: left {rms['left'] * 1e3:.2f} mm, "
            f"right {rms['right'] * 1e3:.2f} mm"
        )
        rates[engine] = rate
    return rates


if __name__ == "__main__":
    default = Path(tempfile.gettempdir()) / "primimit_torso.xml"
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else default)
