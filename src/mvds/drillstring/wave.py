"""The torsional wave model of the drill string in Riemann invariants (docs/theory.md, section 22).

Along the string (x down from the surface), the angular speed omega and the torque tau
(transmitted downward) obey

    rho J d omega/dt = -d tau/dx - k omega,      d tau/dt = -G J d omega/dx       (W1, W2)

(Aarsnes and Shor 2018, Eq. 1-2). With the impedance zeta = J sqrt(G rho) and c = sqrt(G / rho),
the invariants alpha = omega + tau / zeta (travels down at c) and beta = omega - tau / zeta
(travels up) are shifted by one cell per step at the CFL step dt = dx / c, exactly
(no numerical diffusion); omega = (alpha + beta) / 2, tau = zeta (alpha - beta) / 2. The
boundary and interface conditions and the damping step are in :func:`_run`.

The kernel inlines nothing from other modules; it is compiled with mvds's ``njit``
(:mod:`mvds._jit`), stamped with the package's source hash like the engine.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit

__all__ = ["run_kernel"]

#: Index of the energy totals returned by the kernel (J).
E_WORK, E_VISCOUS, E_BIT, E_NUMERICAL, E_STRING, E_BIT_KINETIC, E_TOP_KINETIC, E_SIDE = range(8)
N_ENERGY = 8


@njit(cache=True)
def _bit_speed(R, K, Ts, Wr, mu_s, mu_d, wv, guess):
    """Solve K w + T(w) in R for the bit speed w (the implicit step of the bit, B1-B3).

    T(w) = sign(w) mu(|w|) W r_t with mu(v) = mu_d + (mu_s - mu_d) exp(-v / w_v) for w != 0,
    and T(0) in [-Ts, Ts] (stiction). Returns (w, stuck).
    """
    if abs(R) <= Ts:
        return 0.0, True
    s = 1.0 if R > 0.0 else -1.0
    r = abs(R)
    if Wr == 0.0:
        return s * r / K, False
    if wv == 0.0:  # step law: mu = mu_d in slip
        return s * (r - mu_d * Wr) / K, False
    lo = 0.0
    hi = r / K  # g(hi) = mu(hi) W r >= 0 > g(0+) = mu_s W r - r
    v = min(max(abs(guess), lo), hi)
    for _ in range(100):
        e = math.exp(-v / wv)
        g = K * v + (mu_d + (mu_s - mu_d) * e) * Wr - r
        if g > 0.0:
            hi = v
        else:
            lo = v
        dg = K - (mu_s - mu_d) * e * Wr / wv
        vn = v - g / dg if dg > 0.0 else 0.5 * (lo + hi)
        if not (lo < vn < hi):
            vn = 0.5 * (lo + hi)
        if abs(vn - v) <= 1e-14 * (1.0 + hi):
            v = vn
            break
        v = vn
    return s * v, False


@njit(cache=True)
def _side_step(w, w_before, f_s, f_d, thr, dt, m):
    """The node's speed after a step of side friction (S2): static torque f_s, sliding f_d
    (N*m), node inertia m; the static regime below ``thr`` (of the speed before the step), or
    for thr = 0 when f_s can stop the node within the step (exact Coulomb)."""
    if thr > 0.0:
        static = abs(w_before) < thr
        sg = 1.0 if w_before > 0.0 else -1.0
    else:
        static = abs(w) * m <= f_s * dt
        sg = 1.0 if w > 0.0 else -1.0
    if static:
        imp = f_s * dt / m
        if abs(w) <= imp:
            return 0.0
        return w - imp if w > 0.0 else w + imp
    w2 = w - sg * f_d * dt / m
    if thr == 0.0 and w2 * w < 0.0:
        return 0.0
    return w2


@njit(cache=True)
def run_kernel(off, ncell, zeta, mass, damp, dt, nsteps, top_mode, surf, ramp, I_td, kp, ki,
               Ts, Wr, mu_s, mu_d, wv, I_b, p_node, rec_every, side_s, side_d, side_thr,
               w_top, tau_top, w_bit, tau_bit, stuck, w_plat, frames_w, frames_tau, energy):
    """March the string ``nsteps`` CFL steps from rest (SI).

    Parameters
    ----------
    off, ncell : int64 arrays (n_sec,)
        First slot of each section in the node arrays, and its cells (nodes 0..n).
    zeta, mass, damp : float arrays (n_sec,)
        Impedance zeta_i (N*m*s/rad); node inertia rho J_i dx_i (kg*m^2); the damping
        factor exp(-k_i dt / (rho J_i)) of an interior node per step.
    dt : float
        CFL step, s.
    nsteps : int
        Steps to take.
    top_mode : int
        0: prescribed surface speed; 1: PI controller.
    I_td, kp, ki : float
        Top-drive inertia (kg*m^2) and PI gains (N*m*s/rad, N*m/rad) of mode 1.
    surf, ramp : float
        Surface speed (reference), rad/s, and the ramp time from rest, s.
    Ts, Wr, mu_s, mu_d, wv, I_b : float
        Static torque mu_s W r_t, W r_t (0 off bottom), friction coefficients, weakening speed
        (0: constant mu_d), lumped inertia at the bit.
    p_node : int
        Slot of the platform's node.
    side_s, side_d : float arrays (slots,)
        Side friction of each node (S2), N*m: the largest torque the wall holds a stuck node
        with, and the sliding torque (0: none; boundary slots are 0).
    side_thr : float
        Speed below which a node is in the static regime (Aarsnes and Shor's o_thres), rad/s;
        0: exact Coulomb (stuck when the static torque can stop the node within the step).
    rec_every : int
        Steps between frames of ``frames_w`` / ``frames_tau`` (rows: frames; columns: nodes
        from the surface down, interfaces once); the last step is always a frame.
    w_top, tau_top, w_bit, tau_bit, w_plat : float arrays (nsteps + 1,)
        Filled: surface speed and torque, bit speed and torque on the bit, platform speed.
    stuck : int8 array (nsteps + 1,)
        Filled: 1 while the bit is stuck.
    frames_w, frames_tau : float arrays (frames, nodes)
        Filled: the space-time record of speed (rad/s) and torque (N*m).
    energy : float array (N_ENERGY,)
        Filled: work of the top drive (the motor's in 'pi' mode), dissipated by viscous
        damping, at the bit, by the implicit steps of the lumped inertias (numerical), at
        the end: string energy, bit and top-drive kinetic energy, and by side friction (J).
    """
    ns = off.shape[0]
    last = off[ns - 1] + ncell[ns - 1]
    A = np.zeros(last + 1)
    B = np.zeros(last + 1)
    wt = 0.0  # top-drive speed (state in 'pi' mode)
    e_int = 0.0
    wb = 0.0  # bit speed (state with a lumped inertia)
    work = 0.0
    d_visc = 0.0
    d_bit = 0.0
    d_num = 0.0
    d_side = 0.0
    side = False
    for j in range(side_s.shape[0]):
        if side_s[j] > 0.0 or side_d[j] > 0.0:
            side = True
            break
    wprev = np.zeros(last + 1)
    nframe = 0
    stuck[0] = 1 if Ts > 0.0 else 0
    for n in range(1, nsteps + 1):
        t = n * dt
        if side and side_thr > 0.0:
            for j in range(last + 1):
                wprev[j] = 0.5 * (A[j] + B[j])
        # transport: alpha one cell down, beta one cell up (exact at the CFL step)
        for i in range(ns):
            o = off[i]
            m = ncell[i]
            for j in range(o + m, o, -1):
                A[j] = A[j - 1]
            for j in range(o, o + m):
                B[j] = B[j + 1]
        # top boundary (T1 / T2)
        ref = surf if t >= ramp else surf * t / ramp
        b0 = B[0]
        z0 = zeta[0]
        if top_mode == 0:
            wt = ref
            tq = z0 * (wt - b0)
            work += tq * wt * dt
        else:
            Kt = I_td / dt + kp + ki * dt + z0
            wn = (I_td * wt / dt + kp * ref + ki * (e_int + dt * ref) + z0 * b0) / Kt
            e_int += dt * (ref - wn)
            tm = kp * (ref - wn) + ki * e_int
            d_num += 0.5 * I_td * (wn - wt) ** 2
            wt = wn
            tq = z0 * (wt - b0)
            work += tm * wt * dt
        A[0] = 2.0 * wt - b0
        w_top[n] = wt
        tau_top[n] = tq
        # interfaces: omega and tau continuous (I1)
        for i in range(ns - 1):
            jl = off[i] + ncell[i]
            jr = off[i + 1]
            a = A[jl]
            b = B[jr]
            w = (zeta[i] * a + zeta[i + 1] * b) / (zeta[i] + zeta[i + 1])
            B[jl] = 2.0 * w - a
            A[jr] = 2.0 * w - b
        # bit (B1-B3): I_b dw/dt = zeta (alpha - w) - T(w), implicit Euler, stiction
        a = A[last]
        zl = zeta[ns - 1]
        K = I_b / dt + zl
        w, st = _bit_speed(zl * a + I_b * wb / dt, K, Ts, Wr, mu_s, mu_d, wv, wb)
        tb = zl * (a - w)  # torque of the string on the bit
        if I_b > 0.0:
            d_num += 0.5 * I_b * (w - wb) ** 2
            tb_fric = tb - I_b * (w - wb) / dt
        else:
            tb_fric = tb
        d_bit += tb_fric * w * dt
        wb = w
        B[last] = 2.0 * w - a
        w_bit[n] = w
        tau_bit[n] = tb
        stuck[n] = 1 if st else 0
        # viscous damping of the interior nodes (S1): omega decays, tau unchanged
        for i in range(ns):
            f = damp[i]
            if f == 1.0:
                continue
            o = off[i]
            mi = mass[i]
            for j in range(o + 1, o + ncell[i]):
                w = 0.5 * (A[j] + B[j])
                s = 0.5 * (A[j] - B[j])
                w2 = w * f
                d_visc += 0.5 * mi * (w * w - w2 * w2)
                A[j] = w2 + s
                B[j] = w2 - s
        # side friction of the interior nodes (S2): Coulomb with stiction, tau unchanged
        if side:
            for i in range(ns):
                o = off[i]
                mi = mass[i]
                for j in range(o + 1, o + ncell[i]):
                    if side_s[j] == 0.0 and side_d[j] == 0.0:
                        continue
                    w = 0.5 * (A[j] + B[j])
                    s = 0.5 * (A[j] - B[j])
                    w2 = _side_step(w, wprev[j], side_s[j], side_d[j], side_thr, dt, mi)
                    d_side += 0.5 * mi * (w * w - w2 * w2)
                    A[j] = w2 + s
                    B[j] = w2 - s
            if side_s[last] > 0.0 or side_d[last] > 0.0:  # the bit's half cell
                w = w_bit[n]
                mh = 0.5 * mass[ns - 1] + I_b  # with the lumped inertia it moves with
                w2 = _side_step(w, wprev[last], side_s[last], side_d[last], side_thr, dt, mh)
                if w2 != w:
                    d = w - w2
                    d_side += (0.25 * mass[ns - 1] * (B[last] ** 2 - (B[last] - d) ** 2)
                               + 0.5 * I_b * (w * w - w2 * w2))
                    A[last] -= d
                    B[last] -= d
                    w_bit[n] = w2
                    wb = w2
                    stuck[n] = 1 if w2 == 0.0 else 0
        w_plat[n] = w_bit[n] if p_node == last else 0.5 * (A[p_node] + B[p_node])
        if rec_every > 0 and (n % rec_every == 0 or n == nsteps) and nframe < frames_w.shape[0]:
            _frame(A, B, off, ncell, zeta, frames_w, frames_tau, nframe)
            nframe += 1
    es = 0.0
    for i in range(ns):
        o = off[i]
        s1 = 0.0
        for j in range(o, o + ncell[i]):
            s1 += A[j] * A[j]
        for j in range(o + 1, o + ncell[i] + 1):
            s1 += B[j] * B[j]
        es += 0.25 * mass[i] * s1
    energy[0] = work
    energy[1] = d_visc
    energy[2] = d_bit
    energy[3] = d_num
    energy[4] = es
    energy[5] = 0.5 * I_b * wb * wb
    energy[6] = 0.5 * I_td * wt * wt if top_mode == 1 else 0.0
    energy[7] = d_side


@njit(cache=True)
def _frame(A, B, off, ncell, zeta, fw, ft, k):
    c = 0
    for i in range(off.shape[0]):
        start = 0 if i == 0 else 1
        for j in range(off[i] + start, off[i] + ncell[i] + 1):
            fw[k, c] = 0.5 * (A[j] + B[j])
            ft[k, c] = 0.5 * zeta[i] * (A[j] - B[j])
            c += 1
