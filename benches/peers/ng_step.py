#!/usr/bin/env python3
"""NumPy peer of `cargo bench --bench learn`, cases step/ng300/t0 and step/ng300/t2000.

One full training step of the neural gas of local linear maps (Walter & Schulten 1993, section
II-A-1 with the averaged output of II-B), as src/learn does it, written as a NumPy user would
write it well: every formula vectorised over the units, no Python loop over units.

  recall:  ranking (2) of the units by ||w - u||, ties to the lower index (argpartition of the
           ranks whose weights g, g', g_mix (6), (17) reach the cutoff, then a sort of those);
           averaged output (16)-(17) and the averaged Jacobian of (18), as weighted sums over
           all units (weight 0 beyond the cutoff)
  fine:    theta1 = theta0 + A_mix (u - v0), eq. (18)
  learn:   (9), (5), (10), (4) with rate eps' g'(k) (DeltaA with the old A, then DeltaTheta
           with the updated A and the old w), then (3) with eps g(k); every unit in one array
           operation, rate 0 beyond the cutoff (cheaper in NumPy than gathering the ranked ones)

Schedules as src/learn's defaults (N = 300, t_max = 4000, eps 0.3 -> 0.05, eps' = 0.9,
lambda 150 -> 1, lambda' 50 -> 1, lambda_mix 50 -> 1, cutoff 1e-6, min_dv_px 0.5), frozen at
their values p(t) for t = 0 and t = 2000 as benches/learn.rs freezes them, so that repeated
steps keep the neighbourhood sizes of that point of training. The cost of a step depends on the
data only through those sizes, so the units are drawn from the default init ranges and 256
trials are made from a fixed smooth map (the trials are precomputed and cycled, not timed).

Prints one line per case: `step/ng300/t<T> <nanoseconds per step>` (the median of repeated
timing rounds).
"""

import math
import sys
import time

import numpy as np

N = 300
T_MAX = 4000
CUTOFF = 1e-6
MIN_DV_PX = 0.5


def schedule(initial, final, t, t_max=T_MAX):
    """p(t) = p_i (p_f / p_i)^(t / t_max), held at p_f from t_max on (section IV-A-1)."""
    if initial == final or t >= t_max:
        return final
    return initial * (final / initial) ** (t / t_max)


def rank_count(lam, n):
    """Leading ranks k with exp(-k / lambda) >= cutoff, at most n."""
    if lam == 0.0:
        return 1
    last = math.floor(lam * math.log(1.0 / CUTOFF))
    return n if last >= n else last + 1


class NeuralGas:
    def __init__(self, t, rng):
        self.eps = schedule(0.3, 0.05, t)
        self.eps_prime = 0.9
        self.lam = schedule(150.0, 1.0, t)
        self.lam_prime = schedule(50.0, 1.0, t)
        self.lam_mix = schedule(50.0, 1.0, t)
        self.k_in = rank_count(self.lam, N)
        self.k_out = rank_count(self.lam_prime, N)
        self.k_mix = rank_count(self.lam_mix, N)
        self.k_rank = max(self.k_in, self.k_out, self.k_mix)
        # g(k), g'(k), g_mix(k) of (6), (17) for the ranks above the cutoff
        self.g_in = np.exp(-np.arange(self.k_in) / self.lam)
        self.g_out = np.exp(-np.arange(self.k_out) / self.lam_prime)
        self.g_mix = np.exp(-np.arange(self.k_mix) / self.lam_mix)
        lo = np.zeros(4)
        hi = np.array([560.0, 480.0, 560.0, 480.0])
        jac = 2.7 * math.pi / (180.0 * 60.0)
        self.w = lo + (hi - lo) * rng.random((N, 4))
        self.theta = -math.pi / 2 + math.pi * rng.random((N, 3))
        self.a = -jac + 2 * jac * rng.random((N, 3, 4))

    def ranks(self, u):
        """Ranking (2): the first k_rank units in order of ||w - u||, ties to the lower index."""
        d = self.w - u
        d2 = np.einsum("ij,ij->i", d, d)
        k = self.k_rank
        if k < N:
            idx = np.argpartition(d2, k - 1)[:k]
            return idx[np.lexsort((idx, d2[idx]))]
        return np.argsort(d2, kind="stable")

    def per_unit(self, order, g):
        """The rank weights g(k) moved to the units: g[rank of unit i], 0 beyond the cutoff."""
        out = np.zeros(N)
        out[order[: len(g)]] = g
        return out

    def recall(self, u):
        """Ranking (2) and the averaged output (16)-(17), with the averaged Jacobian of (18)."""
        order = self.ranks(u)
        g = self.per_unit(order, self.g_mix)
        out = self.theta + np.einsum("kij,kj->ki", self.a, u - self.w)
        s = g.sum()
        theta0 = g @ out / s
        a_mix = (g @ self.a.reshape(N, 12)).reshape(3, 4) / s
        return order, theta0, a_mix

    def learn(self, u, order, theta0, v0, theta1, v1):
        """(9), (5), (10), (4) for the output side, then (3); units beyond the cutoff get rate 0."""
        dv = v1 - v0
        dv2 = dv @ dv
        dtheta = theta1 - theta0
        c = self.eps_prime * self.per_unit(order, self.g_out)
        x = v0 - self.w
        if math.sqrt(dv2) >= MIN_DV_PX:
            a_dv = (self.a.reshape(-1, 4) @ dv).reshape(N, 3)
            err = (dtheta - a_dv) * (c / dv2)[:, None]
            self.a += err[:, :, None] * dv
        a_x = np.einsum("kij,kj->ki", self.a, x)
        self.theta += (theta0 - self.theta - a_x) * c[:, None]
        c_in = self.eps * self.per_unit(order, self.g_in)
        self.w += (u - self.w) * c_in[:, None]


def make_trials(rng, count=256):
    """Targets in the image box and trial data from a fixed smooth map theta -> v."""
    m = rng.normal(size=(4, 3)) * 80.0
    centre = np.array([280.0, 240.0, 280.0, 240.0])

    def observe(theta):
        return centre + m @ np.sin(theta)

    trials = []
    for _ in range(count):
        theta_t = rng.uniform(-1.0, 1.0, 3)
        u = observe(theta_t)
        theta0 = theta_t + rng.normal(scale=0.05, size=3)
        v0 = observe(theta0)
        theta1 = theta0 + rng.normal(scale=0.02, size=3)
        v1 = observe(theta1)
        trials.append((u, theta0, v0, theta1, v1))
    return trials


def step(net, trial):
    u, theta0_in, v0, theta1, v1 = trial
    order, theta0, a_mix = net.recall(u)
    theta_fine = theta0_in + a_mix @ (u - v0)  # (18)
    net.learn(u, order, theta0_in, v0, theta1, v1)
    return theta0, theta_fine


def bench(t, rounds=15, min_round_s=0.2):
    rng = np.random.default_rng(2)
    net = NeuralGas(t, rng)
    trials = make_trials(rng)
    i = 0
    for _ in range(200):  # warm-up
        step(net, trials[i % len(trials)])
        i += 1
    # steps per round: enough for min_round_s
    n = 1
    while True:
        start = time.perf_counter()
        for _ in range(n):
            step(net, trials[i % len(trials)])
            i += 1
        if time.perf_counter() - start >= min_round_s:
            break
        n *= 2
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(n):
            step(net, trials[i % len(trials)])
            i += 1
        times.append((time.perf_counter() - start) / n)
    return float(np.median(times)) * 1e9


def main():
    cases = [0, 2000]
    if len(sys.argv) > 1:
        cases = [int(a) for a in sys.argv[1:]]
    for t in cases:
        print(f"step/ng300/t{t} {bench(t):.0f}", flush=True)


if __name__ == "__main__":
    main()
