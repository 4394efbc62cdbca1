"""The linear models behind docs/stability.md (numpy only; /usr/bin/python3).

1. meet_delay under a one-way delay d on every link (section "The stability condition").
   Linearised about a formed chain that moves with the reference (one axis, no
   saturation, the cap inactive), its relays telescope: F_n depends on the leader's
   position only, B_1 on the tail's, so the leader x_1 and the tail x_n form a closed
   pair and every other robot follows them. With the hop delay h = d + dt (the network's
   d and the step each relay waits) and T = (n - 1) h:

     tail:   (s + k/2) X_n = g e^{-sT} X_1,          g = k/2 - k beta (1 + k T / 2)
     leader: (s + k beta + k/2 + (k^2 beta / 2) Phi(s)) X_1 = (k/2) e^{-sT} X_n,
             Phi(s) = h sum_{j=0}^{n-2} e^{-2 s j h}   (each hop advances B by the u it holds)

   char(s) = (s + k beta + k/2 + (k^2 beta/2) Phi(s)) (s + k/2) - (k/2) g e^{-2sT}.
   The law is stable iff every root has Re s < 0. With beta = 1/(2 + kT) (the schedule)
   g = 0 and |Phi| <= T gives Re(...) >= k/2 + k beta (1 - kT/2) > 0 on Re s >= 0: stable
   for every n, d and k > 0. With a fixed beta the boundary is where the rightmost root
   crosses the imaginary axis (boundary_T).

2. The one-step exchange mode of the coupled law in the delayed reading (section "Why
   coupled q = 5 and adaptive fail on chain6"): the linearisation of eqs. (12)-(13) with
   the neighbours' velocities of step k-1, and the same with random sample loss bridged by
   the fallback's prediction (a lost sample: the held one advanced by its velocity).
"""
import numpy as np


# --- 1. meet_delay ---------------------------------------------------------------------

def end_char(s, k, beta, n, h):
    """char(s) of the leader-tail pair (module docstring)."""
    T = (n - 1) * h
    a = k * beta + k / 2
    b = k * k * beta / 2
    g = k / 2 - k * beta * (1 + k * T / 2)
    j = np.arange(max(n - 1, 0))
    with np.errstate(over="ignore", invalid="ignore"):  # Newton may wander to Re s << 0
        phi = h * np.sum(np.exp(-2 * s * j * h))
        return (s + a + b * phi) * (s + k / 2) - (k / 2) * g * np.exp(-2 * s * T)


def scheduled_beta(k, n, h):
    """meet_delay's schedule beta = 1 / (2 + k T), T = (n - 1) h."""
    return 1.0 / (2.0 + k * (n - 1) * h)


def rightmost_root(k, beta, n, h, w_max=8.0):
    """The largest real part among the roots of end_char found by Newton's method from a
    grid of starts 0 <= Im s <= w_max (the roots that decide stability are slow: |s| < k)."""
    best = -np.inf
    f = lambda s: end_char(s, k, beta, n, h)
    for s0r in (0.3, -0.1, -0.5):
        for w0 in np.linspace(0.0, w_max, 33):
            s = complex(s0r, w0)
            for _ in range(80):
                fs = f(s)
                d = (f(s + 1e-7) - fs) / 1e-7
                if d == 0 or not np.isfinite(d):
                    break
                step = fs / d
                s -= step
                if abs(step) < 1e-12 or abs(s) > 50:
                    break
            if abs(s) < 50 and np.isfinite(s) and abs(f(s)) < 1e-8:
                best = max(best, s.real)
    return best


def boundary_n(k, beta, d, dt, n_max=400):
    """The smallest n whose fixed-beta meet_delay is unstable at delay d (None: none up to n_max)."""
    lo = 2
    if rightmost_root(k, beta, n_max, d + dt) < 0:
        return None
    hi = n_max
    while hi - lo > 1:  # stable at lo, unstable at hi
        m = (lo + hi) // 2
        if rightmost_root(k, beta, m, d + dt) < 0:
            lo = m
        else:
            hi = m
    return hi


def boundary_T(k, beta, lo=0.01, hi=60.0, n=200):
    """The relay age T* = (n - 1) h at which a fixed beta loses stability (many short hops)."""
    crit = lambda T: rightmost_root(k, beta, n, T / (n - 1))
    if crit(hi) < 0:
        return np.inf
    for _ in range(40):
        m = 0.5 * (lo + hi)
        if crit(m) < 0:
            lo = m
        else:
            hi = m
    return 0.5 * (lo + hi)


# --- 2. the exchange mode of the coupled law -----------------------------------------------

def coupled_matrix(n, q, k=1.0, dt=0.01):
    """One step of eqs. (12)-(13), delayed reading, per axis, robot 0 at rest at the origin:
    state [x_1..x_n, v_1(k-1)..v_n(k-1)] -> the same at k+1."""
    A = np.zeros((2 * n, 2 * n))
    for col in range(2 * n):
        s = np.zeros(2 * n)
        s[col] = 1.0
        A[:, col] = _coupled_step(s, n, q, k, dt)
    return A


def _coupled_step(s, n, q, k, dt):
    x = np.concatenate([[0.0], s[:n], [0.0]])
    vp = np.concatenate([[0.0], s[n:], [0.0]])
    v = np.zeros(n)
    for i in range(1, n + 1):
        e = x[i - 1] - x[i]
        if i < n:
            ef = x[i] - x[i + 1]
            v[i - 1] = (vp[i - 1] + q * vp[i + 1]) / (1 + q) + k * (e - q * ef)
        else:
            v[i - 1] = vp[i - 1] + k * e
    return np.concatenate([s[:n] + dt * v, v])


def exchange_eigenvalue(n, q, k=1.0, dt=0.01):
    """The eigenvalue of coupled_matrix with negative real part of largest modulus: the
    one-step exchange mode (velocities alternating in sign from step to step)."""
    ev = np.linalg.eigvals(coupled_matrix(n, q, k, dt))
    neg = [e for e in ev if e.real < 0]
    return max(neg, key=abs)


def q_star(n, k=1.0, dt=0.01, lo=0.01, hi=200.0):
    """The coupling ratio above which the exchange mode leaves the unit circle."""
    f = lambda q: abs(exchange_eigenvalue(n, q, k, dt)) - 1.0
    if f(hi) < 0:
        return np.inf
    for _ in range(50):
        m = np.sqrt(lo * hi)
        if f(m) < 0:
            lo = m
        else:
            hi = m
    return hi


def lossy_lyapunov(n, q, loss, k=1.0, dt=0.01, steps=8000, seed=1):
    """Growth rate [1/s] of the linearised coupled law when each neighbour sample is lost
    with probability `loss` (robot 0 is never lost: the leader knows it), a lost sample
    bridged by the fallback's prediction: the held position advanced by the held velocity,
    the held velocity as the neighbour's (docs/fallback.md, a reference at rest)."""
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n) * 1e-3
    vp = np.zeros(n)
    held = np.zeros((n, 2, 3))  # [robot, pred/follower, (p, v, age)]
    acc = 0.0
    for _ in range(steps):
        X = np.concatenate([[0.0], x, [0.0]])
        VP = np.concatenate([[0.0], vp, [0.0]])
        v = np.zeros(n)
        for i in range(1, n + 1):
            seen = []
            for slot, j in ((0, i - 1), (1, i + 1)):
                if j > n:
                    seen.append(None)
                    continue
                h = held[i - 1, slot]
                if j == 0 or rng.random() >= loss:
                    h[:] = (X[j], VP[j], 0.0)
                else:
                    h[2] += 1.0
                seen.append((h[0] + h[2] * dt * h[1], h[1]))
            (pp, vpp), f = seen
            e = pp - X[i]
            if f is None:
                v[i - 1] = vpp + k * e
            else:
                pf, vf = f
                v[i - 1] = (vpp + q * vf) / (1 + q) + k * (e - q * (X[i] - pf))
        x = x + dt * v
        vp = v
        norm = np.sqrt(np.sum(x ** 2) + np.sum(vp ** 2) + np.sum(held[:, :, :2] ** 2))
        acc += np.log(norm)
        x /= norm
        vp /= norm
        held[:, :, :2] /= norm
    return acc / steps / dt
