#!/usr/bin/env python3
"""scipy_bend.py -- an independent solution of the bend scene with SciPy's Radau.

Written from the equations of "Equilibrium and transient response of photo-actuated
Liquid Crystal Elastomer beams" (eqs. 1-15, Appendix A), not from lcebeam's code, with
its own discretization (method of lines, one stiff ODE system for scipy.integrate's
solve_ivp(method='Radau')):

  z (thickness): Chebyshev-Lobatto collocation on nz + 1 points; n_c (eq. 2) at every
    point, T (eq. 3) at the interior points, its two face values eliminated through the
    Robin conditions (12)-(13); Beer-Lambert (eq. 5) integrated exactly on the
    interpolant of (1 - n_c)/d (J = J_face exp(-optical depth from the lit face)); the
    moments <eps_p> and (A/I) <-z eps_p> (eqs. 10-11) by Clenshaw-Curtis.
  S (arc length): Chebyshev-Lobatto on ns + 1 points.  Quasi-static, clamped-free, no
    load: f = 0 by statics (eq. 8 and f(L) = 0), so N = M = 0 and eqs. (10)-(11) give
    eps = <eps_p>, dtheta/dS = kappa_s; theta(S) (theta(0) = 0) by the spectral
    integral of kappa_s, the light's incidence cos(theta + alpha) on the bent beam
    (eqs. 14-15) at every node, the tip r(L) = int_0^L (1 + eps)(cos theta, sin theta)
    dS (eq. 6) by Clenshaw-Curtis.

Reads the scene's numbers from `lcebeam params SCENE` (so it follows the scene file and
--set), writes a history (t, tip_x, tip_y) at every dt_out like history.tsv, prints the
time of the solve_ivp call alone; --ref HISTORY prints max over the run |tip - ref|/L
(--ref-half HALF also against HALF and the Richardson value ref + (ref - half)/3).
make bench-scipy (plots/bench_scipy.sh) runs it; Debian's python3-scipy (make deps-bench).

  /usr/bin/python3 plots/scipy_bend.py [--bin bin/lcebeam] [--scene data/bend.scene]
      [--set k=v ...] [--ns 8] [--nz 8] [--rtol 1e-6] [--atol 1e-9] [--out FILE]
      [--ref HISTORY [--ref-half HISTORY]] [--setup-only]
"""
import argparse
import subprocess
import sys
import time

import numpy as np
from numpy.polynomial import chebyshev as cheb
from scipy.integrate import solve_ivp


def scene_params(binary, scene, sets):
    """Every key in force, as `lcebeam params` prints it (numbers as floats)."""
    cmd = [binary, "params", scene] + [a for kv in sets for a in ("--set", kv)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    p = {}
    for line in out.splitlines():
        k, eq, v = (line.split(None, 2) + ["", ""])[:3]
        if eq != "=" or k.startswith("#"):
            continue
        try:
            p[k] = float(v)
        except ValueError:
            p[k] = v
    return p


def lobatto(n, a, b):
    """Chebyshev-Lobatto points on [a, b] (ascending), the differentiation matrix, the
    integration matrix Q ((Q f)_i = int_a^{x_i} of the interpolant) and the
    Clenshaw-Curtis weights (the last row of Q)."""
    x = -np.cos(np.pi * np.arange(n + 1) / n)
    eye = np.eye(n + 1)
    vinv = np.linalg.inv(cheb.chebvander(x, n))
    d = np.column_stack([cheb.chebval(x, cheb.chebder(e)) for e in eye]) @ vinv
    q = np.column_stack([cheb.chebval(x, cheb.chebint(e, lbnd=-1)) for e in eye]) @ vinv
    s = (b - a) / 2
    return a + s * (x + 1), d / s, q * s, q[-1] * s


class Bend:
    """The method-of-lines system: state y = [n_c (ns+1, nz+1), T - T_0 (ns+1, nz-1)]."""

    def __init__(self, p, ns, nz):
        for key, want in (("bc", "clamped-free"), ("inertia", "off"), ("gravity", 0.0),
                          ("tip_force_x", 0.0), ("tip_force_y", 0.0), ("pulse_off", 0.0),
                          ("lit_from", 0.0), ("lit_to", 1.0)):
            if p[key] != want:
                sys.exit(f"scipy_bend: {key} = {p[key]}: only {key} = {want} is modeled")
        self.p, self.ns, self.nz = p, ns, nz
        h, L = p["h"], p["L"]
        self.z, dz, self.qz, self.wz = lobatto(nz, -h / 2, h / 2)
        self.S, _, self.qs, self.ws = lobatto(ns, 0.0, L)
        both = p["effects"] == "both"
        self.cch = p["C_ch"] if both or p["effects"] == "chemical" else 0.0
        self.cth = p["C_th"] if both or p["effects"] == "thermal" else 0.0
        self.decay = 1.0 / p["tau"] if p["decay"] == "on" else 0.0
        # Robin faces (12)-(13) in u = T - T_0, g = T_env - T_0:
        #   bottom k_a u_z - h_c u = -h_c g, top k_a u_z + h_c u = h_c g
        ka, hc, g = p["k_a"], p["h_c"], p["T_env"] - p["T_0"]
        bc = np.vstack([ka * dz[0] - hc * np.eye(nz + 1)[0],
                        ka * dz[-1] + hc * np.eye(nz + 1)[-1]])
        ib, ii = [0, nz], np.arange(1, nz)
        inv = np.linalg.inv(bc[:, ib])
        self.P = -inv @ bc[:, ii]                 # faces = P u_interior + q
        self.q = inv @ np.array([-hc * g, hc * g])
        d2 = dz @ dz
        diff = ka / (p["rho"] * p["c_s"])          # thermal diffusivity
        self.K = diff * (d2[np.ix_(ii, ii)] + d2[:, ib][ii] @ self.P)
        self.kq = diff * d2[:, ib][ii] @ self.q
        self.nn = (ns + 1) * (nz + 1)

    def fields(self, y):
        """n_c, u = T - T_0 (faces included), eps_bar, kappa_s, theta at the S nodes;
        y is (n,) or (n, k) (k states at once: the vectorized Jacobian)."""
        ns1, nz1 = self.ns + 1, self.nz + 1
        k = y.shape[1] if y.ndim == 2 else 1
        nc = y[:self.nn].reshape(ns1, nz1, k)
        ui = y[self.nn:].reshape(ns1, nz1 - 2, k)
        faces = np.einsum("bi,sik->sbk", self.P, ui) + self.q[None, :, None]
        u = np.concatenate([faces[:, :1], ui, faces[:, 1:]], axis=1)
        eps = -self.cch * nc - self.cth * u                      # eq. (1)
        h = self.p["h"]
        ebar = np.einsum("j,sjk->sk", self.wz, eps) / h           # <eps_p>, eq. (10)
        kap = np.einsum("j,sjk->sk", -self.z * self.wz, eps) * 12 / h**3   # eq. (11)
        theta = self.qs @ kap                                     # theta' = kappa_s
        return nc, ui, ebar, kap, theta

    def rhs(self, t, y):
        p = self.p
        nc, ui, _, _, theta = self.fields(y)
        c = np.cos(theta + p["alpha"])[:, None, :]                # eqs. (14)-(15)
        depth = np.einsum("ij,sjk->sik", self.qz, (1 - nc) / p["d"])   # from the bottom
        depth = np.where(c >= 0, depth[:, -1:, :] - depth, depth)      # from the lit face
        J = p["J"] * np.abs(c) * np.exp(-depth)                   # eq. (5)
        dnc = p["Gamma"] * J * (1 - nc) - self.decay * nc         # eq. (2)
        H = p["zeta"] * (1 - nc) * J + p["U_minus_Delta"] * self.decay * nc   # eq. (4)
        du = (np.einsum("ij,sjk->sik", self.K, ui) + self.kq[None, :, None]
              + H[:, 1:-1] / (p["rho"] * p["c_s"]))               # eq. (3)
        out = np.concatenate([dnc.reshape(self.nn, -1), du.reshape(-1, dnc.shape[2])])
        return out if y.ndim == 2 else out[:, 0]

    def tip(self, y):
        """r(L) = int_0^L (1 + eps)(cos theta, sin theta) dS, eq. (6), for states y (n, k)."""
        _, _, ebar, _, theta = self.fields(y)
        return (self.ws @ ((1 + ebar) * np.cos(theta)), self.ws @ ((1 + ebar) * np.sin(theta)))


def read_history(path, t):
    """t, tip_x, tip_y of a history file whose rows are at the times t."""
    a = np.loadtxt(path, comments="#", usecols=(0, 1, 2), ndmin=2)
    if len(a) != len(t) or np.max(np.abs(a[:, 0] - t)) > 1e-9:
        sys.exit(f"scipy_bend: {path}: output times differ")
    return a[:, 0], a[:, 1], a[:, 2]


def compare(tag, t, dx, dy, L):
    """max over the run and at t = 3 s of |tip - ref| / L."""
    e = np.hypot(dx, dy) / L
    i3 = np.argmin(np.abs(t - 3.0))
    print(f"{tag}max_err_L {e.max():.3e} at_t {t[e.argmax()]:g} {tag}err3_L {e[i3]:.3e}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default="bin/lcebeam")
    ap.add_argument("--scene", default="data/bend.scene")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--ns", type=int, default=8, help="Chebyshev intervals along S")
    ap.add_argument("--nz", type=int, default=8, help="Chebyshev intervals through z")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=1e-9, help="on n_c and T - T_0 [K]")
    ap.add_argument("--out", help="history file (t, tip_x, tip_y)")
    ap.add_argument("--ref", help="a history.tsv to compare with")
    ap.add_argument("--setup-only", action="store_true",
                    help="stop before the solve (an instruction-count baseline)")
    ap.add_argument("--ref-half", help="the same run at half the resolution: also compare"
                    " with the Richardson value ref + (ref - half)/3 (second order)")
    a = ap.parse_args()
    p = scene_params(a.bin, a.scene, a.set)
    m = Bend(p, a.ns, a.nz)
    nout = int(round(p["t_end"] / p["dt_out"]))
    t_eval = np.arange(nout + 1) * p["dt_out"]
    t_eval[-1] = p["t_end"]
    y0 = np.zeros(m.nn + (a.ns + 1) * (a.nz - 1))
    m.rhs(0.0, np.column_stack([y0, y0]))
    if a.setup_only:
        return
    t0 = time.perf_counter()
    sol = solve_ivp(m.rhs, (0.0, p["t_end"]), y0, method="Radau", t_eval=t_eval,
                    rtol=a.rtol, atol=a.atol, vectorized=True)
    solve_s = time.perf_counter() - t0
    if not sol.success:
        sys.exit(f"scipy_bend: solve_ivp failed: {sol.message}")
    x, y = m.tip(sol.y)
    print(f"solve_s {solve_s:.6f} nfev {sol.nfev} njev {sol.njev} nlu {sol.nlu} "
          f"ns {a.ns} nz {a.nz} rtol {a.rtol:g} atol {a.atol:g}")
    if a.out:
        with open(a.out, "w") as f:
            f.write("# t\ttip_x\ttip_y\n")
            f.writelines(f"{t:.17g}\t{xi:.17g}\t{yi:.17g}\n" for t, xi, yi in zip(sol.t, x, y))
    if a.ref:
        tr, xr, yr = read_history(a.ref, sol.t)
        compare("", sol.t, x - xr, y - yr, p["L"])
        if a.ref_half:
            _, xh, yh = read_history(a.ref_half, sol.t)
            compare("half_", sol.t, x - xh, y - yh, p["L"])
            compare("richardson_", sol.t, x - xr - (xr - xh) / 3, y - yr - (yr - yh) / 3, p["L"])


if __name__ == "__main__":
    main()
