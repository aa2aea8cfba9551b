"""scipy peer of `cargo bench --bench peers`: the paper's case, solved by
scipy's solve_ivp(method="DOP853", rtol=1e-10, atol=1e-10) over the paper's
output grid, as a persistent child so interpreter start-up is never timed.

Written from the paper ("Study of the occupant's kinematics during the
frontal impact", eqs. 20-23: A(q) q'' = F(q, q')), not from occupant's Rust
code: it is the independent peer the bench checks occupant against. At
start-up the right-hand side is checked against a second formulation built
from the bodies' positions alone (Newton-Euler through each CG's Jacobian,
no printed equation used), and the paper's energy (eqs. 6, 7) is reported.

Protocol, one command a line on stdin, one answer a line on stdout:
  params        -> `params <json>`: the parameters, grid and tolerances used
  history       -> `history <n>`, then n lines `t theta2 theta3` (repr), the
                   DOP853 solution on the output grid
  time N        -> `time <best_s> <batch> <x1> <theta2> <theta3> <v1> <w2> <w3>`:
                   N batches of `batch` solves (batch chosen once so that a
                   batch lasts >= 20 ms), the best batch's wall time per solve
                   [s] and the final state
  quit          -> exits
If numpy or scipy is missing it prints one line `missing <what>` and exits 0.
"""

import json
import math
import sys
import time

try:
    import numpy as np
    from scipy.integrate import solve_ivp
    import scipy
except ImportError as e:  # the bench prints how to get them
    print(f"missing {e.name or e}", flush=True)
    sys.exit(0)

# The paper's section 3 (scenarios/paper.toml, occupant's built-in case).
M1, M2, M3 = 1026.68, 46.06, 5.52  # kg: car + legs + pelvis, torso, neck + head
L2, L3 = 0.427, 0.240  # m: rod lengths
K01 = 800000.0  # N/m: front structure
K12, K23 = 380.0, 200.0  # N m/rad: hip (on theta2), neck (on theta3 - theta2)
G = 9.81  # m/s^2
Y0 = (0.0, 0.0, 0.0, 15.0, 0.0, 0.0)  # x1, theta2, theta3, x1', theta2', theta3'
T_END = 0.1  # s
RATE_HZ = 10000  # the output grid: k / 10 kHz, k = 0..1000
T_EVAL = np.arange(round(T_END * RATE_HZ) + 1) / RATE_HZ
RTOL = 1e-10
ATOL = 1e-10  # every component; the angles are O(1) rad, x1 O(0.5) m, rates O(10-100)
BATCH_S = 0.02  # a timed batch lasts at least this long

# The coefficients of eqs. (22), (23).
MT = M1 + M2 + M3
B2 = M2 * L2 / 2 + M3 * L2  # a12 / cos(theta2)
B3 = M3 * L3 / 2  # a13 / cos(theta3)
C23 = M3 * L2 * L3 / 2  # a23 / cos(theta2 - theta3)
I2 = M2 * L2**2 / 3 + M3 * L2**2  # a22
I3 = M3 * L3**2 / 3  # a33


def rhs(_t, y):
    """y' for y = (x1, th2, th3, v1, w2, w3): eqs. (22), (23) solved for
    the accelerations by Cramer's rule (A is symmetric: six entries). Scalar
    math, not numpy: on a 3x3 system numpy's per-call cost dominates."""
    x1, th2, th3, v1, w2, w3 = y
    s2, c2 = math.sin(th2), math.cos(th2)
    s3, c3 = math.sin(th3), math.cos(th3)
    s23, c23 = math.sin(th2 - th3), math.cos(th2 - th3)
    a11, a12, a13 = MT, B2 * c2, B3 * c3
    a22, a23, a33 = I2, C23 * c23, I3
    f1 = B2 * w2 * w2 * s2 + B3 * w3 * w3 * s3 - K01 * x1
    f2 = -C23 * w3 * w3 * s23 + B2 * G * s2 - K12 * th2 + K23 * (th3 - th2)
    f3 = C23 * w2 * w2 * s23 + B3 * G * s3 - K23 * (th3 - th2)
    # cofactors of the symmetric A
    c11 = a22 * a33 - a23 * a23
    c12 = a13 * a23 - a12 * a33
    c13 = a12 * a23 - a13 * a22
    c22 = a11 * a33 - a13 * a13
    c23_ = a12 * a13 - a11 * a23
    c33 = a11 * a22 - a12 * a12
    det = a11 * c11 + a12 * c12 + a13 * c13
    ax = (c11 * f1 + c12 * f2 + c13 * f3) / det
    e2 = (c12 * f1 + c22 * f2 + c23_ * f3) / det
    e3 = (c13 * f1 + c23_ * f2 + c33 * f3) / det
    return [v1, w2, w3, ax, e2, e3]


def rhs_newton_euler(y):
    """The same accelerations from the bodies' positions alone: each CG's
    position p_i(q), its Jacobian J_i = dp_i/dq and J_i' q' (so a_i = J_i q''
    + J_i' q'), then sum_i J_i^T (m_i a_i - m_i g) + rotational terms = spring
    torques. No equation of the paper is used: a check of rhs."""
    x1, th2, th3, v1, w2, w3 = y
    q_dot = np.array([v1, w2, w3])
    # CG2 = (x1 + L2/2 sin th2, L2/2 cos th2); CG3 = (x1 + L2 sin th2 + L3/2 sin th3, L2 cos th2 + L3/2 cos th3)
    j1 = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    j2 = np.array([[1.0, L2 / 2 * math.cos(th2), 0.0], [0.0, -L2 / 2 * math.sin(th2), 0.0]])
    j3 = np.array(
        [
            [1.0, L2 * math.cos(th2), L3 / 2 * math.cos(th3)],
            [0.0, -L2 * math.sin(th2), -L3 / 2 * math.sin(th3)],
        ]
    )
    jd2q = np.array([-L2 / 2 * math.sin(th2) * w2**2, -L2 / 2 * math.cos(th2) * w2**2])
    jd3q = np.array(
        [
            -L2 * math.sin(th2) * w2**2 - L3 / 2 * math.sin(th3) * w3**2,
            -L2 * math.cos(th2) * w2**2 - L3 / 2 * math.cos(th3) * w3**2,
        ]
    )
    j_rot2 = np.array([0.0, 1.0, 0.0])  # body 2's angle is theta2, body 3's theta3
    j_rot3 = np.array([0.0, 0.0, 1.0])
    inertia2, inertia3 = M2 * L2**2 / 12, M3 * L3**2 / 12  # rods about their CGs
    mass = (
        M1 * j1.T @ j1
        + M2 * j2.T @ j2
        + M3 * j3.T @ j3
        + inertia2 * np.outer(j_rot2, j_rot2)
        + inertia3 * np.outer(j_rot3, j_rot3)
    )
    gravity = np.array([0.0, -G])
    force = (
        j1.T @ (M1 * gravity)
        + j2.T @ (M2 * gravity - M2 * jd2q)
        + j3.T @ (M3 * gravity - M3 * jd3q)
    )
    # springs: front structure on x1, hip on th2, neck on th3 - th2
    force += np.array([-K01 * x1, -K12 * th2 + K23 * (th3 - th2), -K23 * (th3 - th2)])
    return np.linalg.solve(mass, force)


def energy(y):
    """T + V, the paper's eqs. (6) and (7)."""
    x1, th2, th3, v1, w2, w3 = y
    t = (
        MT * v1**2 / 2
        + (M2 * L2**2 / 6 + M3 * L2**2 / 2) * w2**2
        + M3 * L3**2 / 6 * w3**2
        + B2 * v1 * w2 * math.cos(th2)
        + B3 * v1 * w3 * math.cos(th3)
        + C23 * w2 * w3 * math.cos(th2 - th3)
    )
    v = (
        B2 * G * math.cos(th2)
        + B3 * G * math.cos(th3)
        + K01 * x1**2 / 2
        + K12 * th2**2 / 2
        + K23 * (th3 - th2) ** 2 / 2
    )
    return t + v


def solve():
    sol = solve_ivp(rhs, (0.0, T_END), Y0, method="DOP853", t_eval=T_EVAL, rtol=RTOL, atol=ATOL)
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol


def self_check():
    """The two formulations agree on random states (relative 1e-10), or the
    peer refuses to run. Returns the largest relative difference."""
    rng = np.random.default_rng(24)
    worst = 0.0
    for _ in range(200):
        y = np.concatenate([rng.uniform(-0.6, 0.6, 1), rng.uniform(-2.0, 2.0, 2), rng.uniform(-60, 60, 3)])
        a = np.array(rhs(0.0, y)[3:])
        b = rhs_newton_euler(y)
        worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1.0))))
    if worst > 1e-10:
        raise RuntimeError(f"eqs. (22)-(23) and the Newton-Euler form differ by {worst:.3e}")
    return worst


def main():
    worst = self_check()
    sol = solve()
    e0, e1 = energy(Y0), energy(sol.y[:, -1])
    batch = None
    for line in sys.stdin:
        words = line.split()
        if not words:
            continue
        if words[0] == "params":
            params = {
                "m1": M1, "m2": M2, "m3": M3, "l2": L2, "l3": L3, "k01": K01, "k12": K12,
                "k23": K23, "g": G, "v0": Y0[3], "t_end": T_END, "interval": 1.0 / RATE_HZ,
                "rtol": RTOL, "atol": ATOL, "nfev": int(sol.nfev), "self_check": worst,
                "energy_drift_rel": (e1 - e0) / e0, "scipy": scipy.__version__,
                "numpy": np.__version__, "python": sys.version.split()[0],
            }
            print("params " + json.dumps(params), flush=True)
        elif words[0] == "history":
            # as Python floats: numpy 2's repr of its own is `np.float64(…)`
            lines = [
                f"{float(t)!r} {float(a)!r} {float(b)!r}"
                for t, a, b in zip(sol.t, sol.y[1], sol.y[2])
            ]
            print(f"history {len(lines)}\n" + "\n".join(lines), flush=True)
        elif words[0] == "time":
            if batch is None:
                start = time.perf_counter()
                solve()
                one = time.perf_counter() - start
                batch = max(1, math.ceil(BATCH_S / one))
            best = math.inf
            for _ in range(max(1, int(words[1]))):
                start = time.perf_counter()
                for _ in range(batch):
                    last = solve()
                best = min(best, (time.perf_counter() - start) / batch)
            y = " ".join(repr(float(v)) for v in last.y[:, -1])
            print(f"time {best!r} {batch} {y}", flush=True)
        elif words[0] == "quit":
            return
        else:
            print(f"error unknown command {words[0]!r}", flush=True)


if __name__ == "__main__":
    main()
