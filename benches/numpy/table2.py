#!/usr/bin/env python3
"""Table 2 of Shwe & Yamamoto (2017) over many seeds, in numpy, vectorised over the seeds.

An independent implementation of what `ddpp table2 --seeds K` computes, written from
/work/shared/paper/SPEC.md (the paper's method and the readings checked there), for the speed
comparison of benches/table2-vs-numpy.sh and the check of benches/numpy/compare.py. It is a
benchmark, not part of the project's code or tests.

The runs: seeds j = 0 ... K-1, each on the six columns of Table 2:
  (initial) the nominal model (J / 1.1) and the initial gain (64): does not depend on the data;
  (a) LS on noiseless data, random excitation;
  (b) LS, (c) TLS, (d) TLS with the order-6 prefilter, on noisy data, random excitation;
  (e) TLS with the order-6 prefilter, noisy data, chirp excitation (0 -> 1 Hz).
Columns (a)-(d) share one trajectory per seed (the feedback is from the true state, so the
noise does not enter it); the chirp draws nothing, so (e) has one trajectory for all seeds. The
101 trajectories are simulated as one batch: a Python loop over the 460 samples (and the
integrator's steps within each), every operation on all trajectories at once.

Conventions shared with ddpp so that the data are identical (same seeds, same numbers):
  * random numbers: xoshiro256++ seeded through SplitMix64 (Blackman & Vigna), the excitation
    stream seeded with (1 << 32) | j, the noise stream with (2 << 32) | j; uniforms are the top
    53 bits times 2^-53; normals by Box-Muller (cos first, then sin of the same pair), 6 per
    sample (all states, sigma = 0 ones included), samples 0 ... K;
  * excitation v_i(k) = a_i (2 U - 1), drawn v1 then v2 at each sample;
  * integrator: the exponential Runge-Kutta method ETD3RK of Cox & Matthews (J. Comput. Phys.
    176, 2002) on the linearisation at the upright, with 7 steps per sample graded by 1.25 and
    each step halved (at most 4 times) while its embedded error estimate exceeds 5e-8 (ddpp's
    default), or classical RK4 with `--substeps` equal steps (`--integrator rk4`).

Usage: python3 table2.py [--seeds K] [--json] [--integrator exponential|rk4] [--substeps S]
"""

import argparse
import json
import math
import sys
import time

import numpy as np

# ---------------------------------------------------------------------------------------------
# The paper's setting (SPEC.md sections 1-2; Table 1 of the paper)
# ---------------------------------------------------------------------------------------------
G, MB, MW, R, JW, WIDTH, L_BODY = 9.81, 0.5, 0.07, 0.025, 8.75e-5, 0.12, 0.1073
JB, JPHI, JM, RM, KE, KT, GR, DM, DW = 6.7e-3, 6e-4, 1.3e-4, 0.035, 0.02, 0.02, 30.0, 0.0022, 0.0
H = 0.1  # sampling period (s)
K_SAMPLES = 460
WINDOW_START, WINDOW_LENGTH = 50, 400
PF_ORDER = 6
NOMINAL_DIVISOR = 1.1
F_INIT = [np.array([[1.5216, 124.181, 2.3915, 18.3089]]), np.array([[-6.2764, -0.0646]])]
POLES = [np.array([6.0355e-5, 0.5253, 0.5745, 0.7630]), np.array([6.0426e-5, 0.7835])]
NOISE_STD = np.array([1e-3, 1e-4, 0.0, 0.0, 1e-4, 0.0])
AMPLITUDE = np.array([0.5, 0.1])
CHIRP_F0, CHIRP_F1 = 0.0, 1.0
SUB_STATES = [[0, 1, 2, 3], [4, 5]]
COLUMNS = ["initial", "a", "b", "c", "d", "e"]
METRICS = ["dlAd1", "dA1", "dB1", "dlA1", "dG1", "dlAd2", "dA2", "dB2", "dlA2", "dG2"]
PAPER = [
    [0.2426, 0.5317, 0.0025, 0.0511, 42.333, 0.0029, 0.0001, 0.0004, 0.0001, 0.0036],
    [0.0007, 0.0016, 0.0000, 0.0000, 0.0082, 0.0000, 0.0000, 0.0000, 0.0000, 0.0002],
    [0.4597, 36.295, 0.3400, 0.3920, 629.67, 0.0092, 0.0288, 0.0031, 0.0090, 0.0525],
    [0.1367, 1.6678, 0.0481, 0.0194, 44.718, 0.0024, 0.0064, 0.0002, 0.0012, 0.0073],
    [0.0466, 1.8763, 0.0415, 0.0177, 29.324, 0.0007, 0.0005, 0.0002, 0.0004, 0.0019],
    [1.2530, 17.246, 0.2932, 0.4695, 106.04, 0.0017, 0.0007, 0.0002, 0.0001, 0.0019],
]
EXP_STEPS, EXP_GRADING, EXP_HALVINGS, EXP_TOLERANCE = 7, 1.25, 4, 5e-8


# ---------------------------------------------------------------------------------------------
# Random numbers: xoshiro256++ / SplitMix64, vectorised over the streams
# ---------------------------------------------------------------------------------------------
def _u64(x):
    return np.uint64(x)


def splitmix64_states(seeds):
    """The xoshiro256++ state (4 arrays) of SplitMix64-seeded generators, one per seed."""
    x = seeds.astype(np.uint64).copy()
    out = []
    for _ in range(4):
        x = x + _u64(0x9E3779B97F4A7C15)
        z = x.copy()
        z = (z ^ (z >> _u64(30))) * _u64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> _u64(27))) * _u64(0x94D049BB133111EB)
        out.append(z ^ (z >> _u64(31)))
    return out


def xoshiro_draws(seeds, count):
    """count 64-bit outputs of xoshiro256++ per seed: shape (len(seeds), count)."""
    s0, s1, s2, s3 = splitmix64_states(seeds)
    out = np.empty((count, len(seeds)), dtype=np.uint64)
    c17, c23, c41, c45, c19 = _u64(17), _u64(23), _u64(41), _u64(45), _u64(19)
    t = np.empty_like(s0)
    for i in range(count):
        r = s0 + s3
        out[i] = ((r << c23) | (r >> c41)) + s0
        np.left_shift(s1, c17, out=t)
        s2 ^= s0
        s3 ^= s1
        s1 ^= s2
        s0 ^= s3
        s2 ^= t
        s3 = (s3 << c45) | (s3 >> c19)
    return out.T


def uniforms(bits):
    """rand's StandardUniform for f64: the top 53 bits times 2^-53, on [0, 1)."""
    return (bits >> _u64(11)).astype(np.float64) * (1.0 / 9007199254740992.0)


def box_muller(u):
    """Normals from uniforms taken in pairs (u_a, u_b): r cos(2 pi u_b), then r sin(2 pi u_b),
    r = sqrt(-2 ln(1 - u_a))."""
    ua, ub = u[:, 0::2], u[:, 1::2]
    radius = np.sqrt(-2.0 * np.log(1.0 - ua))
    angle = 2.0 * math.pi * ub
    z = np.empty_like(u)
    z[:, 0::2] = radius * np.cos(angle)
    z[:, 1::2] = radius * np.sin(angle)
    return z


def excitation_random(seeds):
    """v (S, K, 2): a_i (2 U - 1), v1 then v2 at each sample, stream (1 << 32) | seed."""
    streams = (np.uint64(1) << np.uint64(32)) | seeds.astype(np.uint64)
    u = uniforms(xoshiro_draws(streams, 2 * K_SAMPLES)).reshape(len(seeds), K_SAMPLES, 2)
    return AMPLITUDE * (2.0 * u - 1.0)


def excitation_chirp():
    """v (K, 2): a_i cos(2 pi (f0 t + (f1 - f0) t^2 / (2 t1))), t = k h, t1 = K h."""
    t = np.arange(K_SAMPLES) * H
    t1 = K_SAMPLES * H
    phase = 2.0 * math.pi * (CHIRP_F0 * t + (CHIRP_F1 - CHIRP_F0) * t * t / (2.0 * t1))
    return AMPLITUDE[None, :] * np.cos(phase)[:, None]


def standard_noise(seeds):
    """Standard normals (S, K+1, 6), 6 per sample, stream (2 << 32) | seed."""
    streams = (np.uint64(2) << np.uint64(32)) | seeds.astype(np.uint64)
    n = 6 * (K_SAMPLES + 1)
    z = box_muller(uniforms(xoshiro_draws(streams, n)))
    return z.reshape(len(seeds), K_SAMPLES + 1, 6)


# ---------------------------------------------------------------------------------------------
# Matrix exponential, phi-functions, the robot's linear models
# ---------------------------------------------------------------------------------------------
def expm(a):
    """e^a by scaling and squaring with a degree-20 Taylor polynomial (||a / 2^s||_1 <= 1/4,
    truncation below 1e-30 relative)."""
    norm = np.abs(a).sum(axis=0).max()
    s = max(0, int(math.ceil(math.log2(norm / 0.25)))) if norm > 0.25 else 0
    b = a / 2.0 ** s
    n = a.shape[0]
    term = np.eye(n)
    result = np.eye(n)
    for j in range(1, 21):
        term = term @ b / j
        result = result + term
    for _ in range(s):
        result = result @ result
    return result


def phi_functions(a, p=3):
    """[e^a, phi_1(a), ..., phi_p(a)] from the exponential of the augmented block matrix
    [[a, I, 0..], [0, 0, I ..], ..., [0 ... 0]] (Al-Mohy & Higham 2011, sec. 2)."""
    n = a.shape[0]
    w = np.zeros((n * (p + 1), n * (p + 1)))
    w[:n, :n] = a
    for k in range(p):
        w[k * n:(k + 1) * n, (k + 1) * n:(k + 2) * n] = np.eye(n)
    e = expm(w)
    return [e[:n, k * n:(k + 1) * n] for k in range(p + 1)]


class Robot:
    """Eq. (50) and its linearisation (51)-(55), with J1, J2 divided by `divisor`."""

    def __init__(self, divisor=1.0):
        d = WIDTH / 2.0
        gr2 = GR * GR
        self.db = gr2 * KT * KE / RM + GR * DM
        self.bv = GR * KT / RM
        self.j11 = (2.0 * (JW + gr2 * JM) + (2.0 * MW + MB) * R * R) / divisor
        self.j12c = -2.0 * gr2 * JM / divisor
        self.j12cos = MB * L_BODY * R / divisor
        self.j22 = (JB + 2.0 * gr2 * JM + MB * L_BODY * L_BODY) / divisor
        self.j2c = (JPHI + 2.0 * d * d / (R * R) * (JW + gr2 * JM) + 2.0 * MW * d * d) / divisor
        self.j2s = MB * L_BODY * L_BODY / divisor
        self.d = d
        self.mbl = MB * L_BODY
        self.d2 = 2.0 * d * d / (R * R) * (self.db + DW)

    def accelerations(self, x, u):
        """x (6, S), u (2, S) -> the rows theta_w'', theta_b'', phi'' (3, S) of eq. (50) (yaw
        coupling with l^2, SPEC.md)."""
        tb, dtw, dtb, dphi = x[1], x[2], x[3], x[5]
        s, c = np.sin(tb), np.cos(tb)
        j12 = self.j12c + self.j12cos * c
        det = self.j11 * self.j22 - j12 * j12
        h1 = self.bv * u[0]
        d1w = 2.0 * ((self.db + DW) * dtw - self.db * dtb)
        d1b = 2.0 * (-self.db * dtw + self.db * dtb)
        rhs_w = h1 - d1w + self.mbl * s * R * dtb * dtb
        rhs_b = -h1 - d1b + self.mbl * s * (G + L_BODY * c * dphi * dphi)
        out = np.empty((3, x.shape[1]))
        out[0] = (self.j22 * rhs_w - j12 * rhs_b) / det
        out[1] = (-j12 * rhs_w + self.j11 * rhs_b) / det
        j2 = self.j2c + self.j2s * s * s
        out[2] = (self.d / R * self.bv * u[1] - self.d2 * dphi - 2.0 * self.mbl * L_BODY * s * c * dtb * dphi) / j2
        return out

    def derivative(self, x, u):
        """dx/dt (6, S) of eq. (50)."""
        out = np.empty_like(x)
        out[0], out[1], out[4] = x[2], x[3], x[5]
        out[[2, 3, 5]] = self.accelerations(x, u)
        return out

    def linearised(self):
        """[(Ac1, Bc1), (Ac2, Bc2)] at the upright."""
        j1 = np.array([[self.j11, self.j12c + self.j12cos], [self.j12c + self.j12cos, self.j22]])
        k1 = np.array([[0.0, 0.0], [0.0, -self.mbl * G]])
        d1 = np.array([[2.0 * (self.db + DW), -2.0 * self.db], [-2.0 * self.db, 2.0 * self.db]])
        h1 = np.array([[self.bv], [-self.bv]])
        a1 = np.zeros((4, 4))
        a1[0, 2] = a1[1, 3] = 1.0
        a1[2:, :2] = -np.linalg.solve(j1, k1)
        a1[2:, 2:] = -np.linalg.solve(j1, d1)
        b1 = np.zeros((4, 1))
        b1[2:] = np.linalg.solve(j1, h1)
        a2 = np.array([[0.0, 1.0], [0.0, -self.d2 / self.j2c]])
        b2 = np.array([[0.0], [self.d / R * self.bv / self.j2c]])
        return [(a1, b1), (a2, b2)]

    def discrete(self, h=H):
        """Exact zero-order-hold discretisation of both subsystems (eq. (59))."""
        out = []
        for a, b in self.linearised():
            n, m = b.shape
            aug = np.zeros((n + m, n + m))
            aug[:n, :n] = a * h
            aug[:n, n:] = b * h
            e = expm(aug)
            out.append((e[:n, :n], e[:n, n:]))
        return out


# ---------------------------------------------------------------------------------------------
# Integrators, all trajectories at once (state arrays are (6, S))
# ---------------------------------------------------------------------------------------------
class Exponential:
    """ETD3RK (Cox & Matthews 2002) on x' = L x + N(x, u), L = blockdiag(Ac1, Ac2):
        a  = e^{dL/2} x + (d/2) phi1(dL/2) N1,   b = e^{dL} x + d phi1(dL) (2 N2 - N1)
        x+ = e^{dL} x + d [(phi1 - 3 phi2 + 4 phi3) N1 + (4 phi2 - 8 phi3) N2 + (4 phi3 - phi2) N3]
    error estimate d (4 phi3 - phi2)(N1 - 2 N2 + N3) (the embedded second-order pair); N is
    non-zero only in the rows of the accelerations (2, 3, 5)."""

    COLS = [2, 3, 5]

    def __init__(self, robot, steps=EXP_STEPS, tolerance=EXP_TOLERANCE):
        self.robot = robot
        (a1, _), (a2, _) = robot.linearised()
        self.lin = np.zeros((6, 6))
        self.lin[:4, :4] = a1
        self.lin[4:, 4:] = a2
        self.lin_rows = self.lin[self.COLS]  # (3, 6)
        self.tolerance = tolerance
        total = sum(EXP_GRADING ** j for j in range(steps))
        self.ladders = []
        for j in range(steps):
            delta = H * EXP_GRADING ** j / total
            self.ladders.append([self._coefficients(delta / 2.0 ** level) for level in range(EXP_HALVINGS + 1)])

    def _coefficients(self, delta):
        full = phi_functions(self.lin * delta)
        half = phi_functions(self.lin * (delta / 2.0))
        p1, p2, p3 = (m[:, self.COLS] for m in full[1:])
        return (half[0], full[0], delta / 2.0 * half[1][:, self.COLS], delta * p1,
                delta * (p1 - 3.0 * p2 + 4.0 * p3), delta * (4.0 * p2 - 8.0 * p3), delta * (4.0 * p3 - p2))

    def _remainder(self, y, u):
        return self.robot.accelerations(y, u) - self.lin_rows @ y

    def _step(self, co, x, u):
        e_half, e_full, q_half, q_full, w1, w2, w3 = co
        n1 = self._remainder(x, u)
        n2 = self._remainder(e_half @ x + q_half @ n1, u)
        ex = e_full @ x
        n3 = self._remainder(ex + q_full @ (2.0 * n2 - n1), u)
        y = ex + w1 @ n1 + w2 @ n2 + w3 @ n3
        est = np.abs(w3 @ (n1 - 2.0 * n2 + n3)).max(axis=0)
        return y, est

    def _advance(self, ladder, level, x, u):
        y, est = self._step(ladder[level], x, u)
        if level < EXP_HALVINGS:
            bad = np.nonzero(est > self.tolerance)[0]  # a NaN estimate is not refined
            if bad.size:
                xb, ub = x[:, bad], u[:, bad]
                mid = self._advance(ladder, level + 1, xb, ub)
                y[:, bad] = self._advance(ladder, level + 1, mid, ub)
        return y

    def sample(self, x, u):
        for ladder in self.ladders:
            x = self._advance(ladder, 0, x, u)
        return x


class Rk4:
    """Classical RK4 with `substeps` equal steps per sample."""

    def __init__(self, robot, substeps=40):
        self.robot, self.substeps = robot, substeps

    def sample(self, x, u):
        f = self.robot.derivative
        dt = H / self.substeps
        for _ in range(self.substeps):
            k1 = f(x, u)
            k2 = f(x + dt / 2.0 * k1, u)
            k3 = f(x + dt / 2.0 * k2, u)
            k4 = f(x + dt * k3, u)
            x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return x


def simulate(integrator, v):
    """Closed loop u(k) = F x(k) + v(k) from x = 0, input held over each sample.
    v (S, K, 2) -> states (S, K+1, 6), inputs (S, K, 2)."""
    s = v.shape[0]
    f1, f2 = F_INIT[0][0], F_INIT[1][0]
    states = np.zeros((K_SAMPLES + 1, 6, s))
    inputs = np.zeros((K_SAMPLES, 2, s))
    vt = np.ascontiguousarray(v.transpose(1, 2, 0))
    x = np.zeros((6, s))
    for k in range(K_SAMPLES):
        u = np.stack([f1 @ x[:4], f2 @ x[4:]]) + vt[k]
        inputs[k] = u
        x = integrator.sample(x, u)
        states[k + 1] = x
    fell = ~np.isfinite(states).all(axis=(0, 1)) | (np.abs(states[:, 1]).max(axis=0) > math.pi / 2)
    return states.transpose(2, 0, 1), inputs.transpose(2, 0, 1), fell


# ---------------------------------------------------------------------------------------------
# Data-driven pole placement (SPEC.md section 3), vectorised over the seeds
# ---------------------------------------------------------------------------------------------
def canonical_pair(poles):
    """Controllable canonical form of the poles: Ad = [0 I; -a_n ... -a_1], Bd = e_n."""
    n = len(poles)
    c = np.real(np.poly(poles))
    ad = np.zeros((n, n))
    ad[np.arange(n - 1), np.arange(1, n)] = 1.0
    ad[n - 1] = -c[:0:-1]
    bd = np.zeros((n, 1))
    bd[n - 1, 0] = 1.0
    return ad, bd


def data_factor(x0, u0, order):
    """R of the QR factorisation of D = [(X0P1 Phi)^T (X0P2 Phi)^T (U0 Phi)^T] (S, L, 2n+m),
    Phi the order-M moving average (eqs. (31)-(35)). x0 (S, N+1, n), u0 (S, N, m)."""
    d = np.concatenate([x0[:, 1:], x0[:, :-1], u0], axis=2)
    if order > 1:
        d = np.lib.stride_tricks.sliding_window_view(d, order, axis=1).sum(axis=-1) / order
    return np.linalg.qr(d, mode="r")


def reduced_system(rd, ad, bd):
    """A matrix C with C^T C = [X U]^T [X U] (eqs. (18)-(21)): [X U] = (I_n (x) D) G and
    D = Q R, so C = (I_n (x) R) G, (S, n(2n+m), k+1), k = (n+m) n; eta = [rows of T, rows of F]."""
    n, m = bd.shape
    p, k = 2 * n + m, (n + m) * n
    blocks = []
    for j in range(n):
        g = np.zeros((p, k + 1))
        for c in range(n + m):
            for s in range(n):
                if c < n:
                    g[s, c * n + s] = 1.0 if c == j else 0.0  # S1 = [I 0]
                    g[n + s, c * n + s] = -ad[j, c]  # S2 = [-Ad Bd]
                else:
                    g[n + s, c * n + s] = bd[j, c - n]
        g[2 * n:, k] = bd[j]  # U = (Bd (x) U0^T) vec(I_m)
        blocks.append(rd @ g)
    return np.concatenate(blocks, axis=1)


def solve(c, ad, bd, method):
    """LS or TLS solution of X eta = U on the reduced system; the model of eq. (22).
    Returns F (S, m, n), A_hat, B_hat and a mask of the seeds whose solve failed."""
    s_count = c.shape[0]
    n, m = bd.shape
    k = (n + m) * n
    failed = np.zeros(s_count, dtype=bool)
    if method == "ls":
        q, rx = np.linalg.qr(c[:, :, :k])
        rhs = np.einsum("sij,si->sj", q, c[:, :, k])
        sv = np.linalg.svd(rx, compute_uv=False)
        failed |= ~(sv[:, -1] > 1e-13 * sv[:, 0])
        eta = np.linalg.solve(rx, rhs[..., None])[..., 0]
    else:
        _, sv, vh = np.linalg.svd(c, full_matrices=False)
        v = vh[:, k, :]  # right singular vector of the smallest singular value
        failed |= sv[:, k - 1] - sv[:, k] <= 1e-12 * sv[:, 0]
        failed |= np.abs(v[:, k]) <= 1e-12
        eta = -v[:, :k] / v[:, k:k + 1]  # eq. (29)
    t = eta[:, :n * n].reshape(s_count, n, n)
    f = eta[:, n * n:].reshape(s_count, m, n)
    ts = np.linalg.svd(t, compute_uv=False)
    failed |= ~(ts[:, -1] > 1e-12 * ts[:, 0])
    a_hat = np.linalg.solve(t, ad @ t - bd @ f)  # eq. (22)
    b_hat = np.linalg.solve(t, np.broadcast_to(bd, (s_count, n, m)))
    return f, a_hat, b_hat, failed


def matlab_sort(z):
    """Each row sorted as MATLAB's sort: by value if all real, else by modulus, ties by angle."""
    complex_rows = (z.imag != 0).any(axis=-1, keepdims=True)
    by_angle = np.argsort(np.angle(z), axis=-1, kind="stable")
    za = np.take_along_axis(z, by_angle, axis=-1)
    zc = np.take_along_axis(za, np.argsort(np.abs(za), axis=-1, kind="stable"), axis=-1)
    zr = np.take_along_axis(z, np.argsort(z.real, axis=-1, kind="stable"), axis=-1)
    return np.where(complex_rows, zc, zr)


def metrics(a, b, f, a_hat, b_hat, poles):
    """The five metrics of eqs. (65)-(67) and Table 2's Delta G, (S, 5)."""
    closed = matlab_sort(np.linalg.eigvals(a + b @ f))
    target = np.sort(poles.astype(complex))
    pole_error = np.abs(closed - target).max(axis=-1)
    a_error = np.sqrt(((a - a_hat) ** 2).sum(axis=(-2, -1)))
    b_error = np.sqrt(((b - b_hat) ** 2).sum(axis=(-2, -1)))
    model = np.abs(matlab_sort(np.linalg.eigvals(a)) - matlab_sort(np.linalg.eigvals(a_hat))).max(axis=-1)
    g, g_hat = np.broadcast_to(b, b_hat.shape), b_hat
    total = np.zeros(b_hat.shape[0])
    for _ in range(10):
        total = total + ((g - g_hat) ** 2).sum(axis=(-2, -1))
        g, g_hat = a @ g, a_hat @ g_hat
    return np.stack([pole_error, a_error, b_error, model, np.sqrt(total) / H], axis=-1)


# ---------------------------------------------------------------------------------------------
# Table 2
# ---------------------------------------------------------------------------------------------
def table2(seeds, integrator_kind="exponential", substeps=40, timings=None):
    clock = time.perf_counter
    t0 = clock()
    seed_ids = np.arange(seeds, dtype=np.uint64)
    robot = Robot(1.0)
    truth = robot.discrete()
    nominal = Robot(NOMINAL_DIVISOR).discrete()
    targets = [canonical_pair(p) for p in POLES]
    integ = Exponential(robot) if integrator_kind == "exponential" else Rk4(robot, substeps)
    t1 = clock()
    v = np.concatenate([excitation_random(seed_ids), excitation_chirp()[None]], axis=0)
    z = standard_noise(seed_ids) * NOISE_STD  # (S, K+1, 6)
    t2 = clock()
    states, inputs, fell = simulate(integ, v)
    t3 = clock()
    random_states, chirp_states = states[:seeds], states[seeds:]
    random_inputs, chirp_inputs = inputs[:seeds], np.broadcast_to(inputs[seeds:], (seeds, K_SAMPLES, 2))
    lo, hi = WINDOW_START, WINDOW_START + WINDOW_LENGTH
    values = np.full((6, seeds, 10), np.nan)
    # (initial): the nominal model and the initial gain, whatever the data.
    for s in range(2):
        a, b = truth[s]
        values[0, :, 5 * s:5 * s + 5] = metrics(a, b, F_INIT[s][None], nominal[s][0][None], nominal[s][1][None], POLES[s])[0]
    records = {
        "a": (random_states, random_inputs, False),
        "noisy": (random_states + z, random_inputs, False),
        "e": (chirp_states + z, chirp_inputs, True),
    }
    solves = [("a", 1, 1, "ls"), ("noisy", 1, 2, "ls"), ("noisy", 1, 3, "tls"), ("noisy", PF_ORDER, 4, "tls"), ("e", PF_ORDER, 5, "tls")]
    for s in range(2):
        idx = SUB_STATES[s]
        a, b = truth[s]
        ad, bd = targets[s]
        factors = {}
        for record, order, col, method in solves:
            measured, u, chirp = records[record]
            key = (record, order)
            if key not in factors:
                x0 = measured[:, lo:hi + 1][:, :, idx]
                u0 = u[:, lo:hi, s:s + 1]
                factors[key] = reduced_system(data_factor(x0, u0, order), ad, bd)
            f, a_hat, b_hat, failed = solve(factors[key], ad, bd, method)
            with np.errstate(all="ignore"):
                met = metrics(a, b, f, a_hat, b_hat, POLES[s])
            fell_here = fell[seeds:] if chirp else fell[:seeds]
            met[failed | fell_here | ~np.isfinite(met).all(axis=-1)] = np.nan
            values[col, :, 5 * s:5 * s + 5] = met
    t4 = clock()
    rows = []
    for col, name in enumerate(COLUMNS):
        for k, metric in enumerate(METRICS):
            x = values[col, :, k]
            x = x[np.isfinite(x)]
            p50, p10, p90 = np.percentile(x, [50, 10, 90]) if x.size else (math.nan,) * 3
            rows.append({"column": name, "metric": metric, "paper": PAPER[col][k], "median": float(p50), "p10": float(p10),
                         "p90": float(p90), "failures": int(seeds - x.size)})
    if timings is not None:
        timings.update({"setup": t1 - t0, "random numbers": t2 - t1, "simulation": t3 - t2, "solves and metrics": t4 - t3})
    return {"seeds": seeds, "rows": rows}, values


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=100)
    ap.add_argument("--json", action="store_true", help="JSON (the layout of `ddpp table2 --json`)")
    ap.add_argument("--integrator", choices=["exponential", "rk4"], default="exponential")
    ap.add_argument("--substeps", type=int, default=40, help="RK4 steps per sample (--integrator rk4)")
    ap.add_argument("--timings", action="store_true", help="print the stages' times on stderr")
    ap.add_argument("--dump", metavar="FILE", help="save every run's ten values (npy, shape 6 x seeds x 10)")
    args = ap.parse_args()
    if not 1 <= args.seeds <= 100000:
        sys.exit(f"--seeds must be between 1 and 100000 (got {args.seeds})")
    timings = {}
    out, values = table2(args.seeds, args.integrator, args.substeps, timings)
    if args.dump:
        np.save(args.dump, values)
    if args.timings:
        print(" ".join(f"{k}: {v:.3f} s;" for k, v in timings.items()), file=sys.stderr)
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(f"Table 2 over {args.seeds} seeds (numpy, {args.integrator}): paper | median [p10, p90]")
    for r in out["rows"]:
        print(f"{r['column']:>8} {r['metric']:>6} {r['paper']:>10.4g} | {r['median']:.4g} [{r['p10']:.4g}, {r['p90']:.4g}]"
              + (f" ({r['failures']} failed)" if r["failures"] else ""))


if __name__ == "__main__":
    main()
