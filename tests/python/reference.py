"""A plain-numpy reference of chute's NOC scheme: readable, slow, and the same algorithm as the C++.

The tests' oracle, kept with them (not part of the installed package); benchmarks/bench.py times it.

This module re-implements, with numpy arrays and no C++, one time step of
``cpp/include/chute/central_scheme.hpp`` and the time loop of ``simulation.hpp``: the non-oscillatory
central scheme of Nessyahu & Tadmor (1990) in the non-staggered form of Jiang et al. (1998), as used
for avalanches by Tai et al. (2002) and Pudasaini & Kroener (2008, sec. II) for

    dh/dt + d(hu)/dx = 0,
    d(hu)/dt + d(hu^2)/dx + K d(g cos(zeta) h^2 / 2)/dx = h (g sin(zeta) - g cos(zeta) tan(delta) sgn u)

(paper eq. 1; K active where the flow extends, passive otherwise, ``physics.k_switch``;
docs/physics.md). Every depth threshold is a fraction of the depth scale H (``depth_scale``). The steps, in the
order of ``CentralScheme::step``:

1. ghost cells (three per end): a wall mirrors the state's deviation from a balanced linear profile
   (h about it, m odd), outflow copies the last cell;
2. predictor: limited differences w'_j = L(w_j - w_j-1, w_j+1 - w_j) (zero next to a dry cell) and
   the half-step values w_j^{n+1/2} = w_j - (lambda/2) A(w_j) w'_j + (dt/2) s,
   A = [[0, 1], [beta h - u^2, 2u]], Coulomb friction as a projection; the static hold of every
   interface whose two cells friction brings to rest within the step;
3. staggered corrector on [x_j, x_j+1]: the average of the reconstruction minus the flux difference
   at the half step, the pressure with one K per control volume, gravity, friction over dt;
4. projection back to the cell centres (limited differences zero next to a dry staggered cell; depth
   in flux form through x_j+1/2, never against the flow of both neighbours, into a resting wet cell
   at least the upwind flux; momentum averaged, the new velocity kept inside the invariant domain
   of the old state's Riemann invariants);
   positivity repair of the staggered and of the final depths by scaling outgoing fluxes;
5. the CFL step dt = C dx / max(|u| + sqrt(K_max g cos(zeta) h)), the speed after a step taken with
   a single-precision square root as in the C++, landing exactly on each output time.

Every expression keeps the C++'s order of floating-point operations, so that the two agree to
round-off (``tests/python/test_reference.py`` checks it; ``benchmarks/bench.py`` times them side by side).

Not included: the silo gate (``boundary.upstream = "inflow"``: use the C++), the tracers of
``inflow.materials``, the series diagnostics, and the numerical-fault checks beyond a non-finite speed.
Usage::

    import chute
    import reference                            # with tests/python on sys.path (pytest puts it there)
    sc = chute.Scenario.from_toml("scenarios/dam_break.toml").with_values({"numerics.cells": 200})
    x, h, u, steps = reference.run(sc)          # the state at output.t_end
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Physics", "LIMITERS", "NocReference", "depth_scale", "run"]

GHOSTS = 3  # the NOC stencil reaches three cells beyond an end (state.hpp)


# --- limiters (limiters.hpp): limited difference from the backward a and forward b differences ---

def _same_sign(a, b):
    """(sgn a + sgn b) / 2: 1, -1, or 0 when a and b disagree."""
    return np.copysign(0.5, a) + np.copysign(0.5, b)


def minmod(a, b):
    return _same_sign(a, b) * np.minimum(np.abs(a), np.abs(b))


def woodward(a, b):  # monotonized central: minmod(2a, (a + b)/2, 2b)
    return _same_sign(a, b) * np.minimum(2.0 * np.minimum(np.abs(a), np.abs(b)), 0.5 * np.abs(a + b))


def superbee(a, b):
    p, q = np.abs(a), np.abs(b)
    return _same_sign(a, b) * np.maximum(np.minimum(2.0 * p, q), np.minimum(p, 2.0 * q))


def vanleer(a, b):
    ab = a * b
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ab > 0.0, 2.0 * ab / (a + b), 0.0)


LIMITERS = {"minmod": minmod, "woodward": woodward, "superbee": superbee, "vanleer": vanleer}


def _friction(m_trial, impulse):
    """Coulomb friction as a projection: |m| reduced by the impulse bound, never reversed."""
    return np.copysign(np.maximum(np.abs(m_trial) - impulse, 0.0), m_trial)


def _max(a, b):
    """std::max(a, b): a unless a < b (np.maximum returns b on a tie, e.g. of -0.0 and 0.0)."""
    return np.where(a < b, b, a)


def _min(a, b):
    """std::min(a, b): a unless b < a."""
    return np.where(b < a, b, a)


def depth_scale(d: dict, initial_max: float = 0.0) -> float:
    """m, the depth scale H (scenario.hpp, depth_scale): the deepest of the gate opening (upstream
    inflow; the hydrograph's depths if given) and the initial depths, or ``initial_max``; the channel's
    length for a channel that holds and receives nothing."""
    h = initial_max
    if d["boundary"]["upstream"] == "inflow":
        rows = d["inflow"]["hydrograph"]
        h = max(h, 0.0 if rows else d["inflow"]["depth"])
        for row in rows:  # [time, depth, velocity]
            h = max(h, row[1])
    ini = d["initial"]
    if ini["kind"] == "dam-break":
        h = max(h, ini["depth_left"], ini["depth_right"])
    if ini["kind"] == "block":
        h = max(h, ini["depth"])
    return h if h > 0.0 else d["channel"]["length"]


# --- point physics (savage_hutter.hpp) ---

@dataclass(frozen=True)
class Physics:
    k_active: float
    k_passive: float
    g_normal: float      # m/s^2, g cos(zeta)
    g_along: float       # m/s^2, g sin(zeta), 0 without net driving
    friction: float      # m/s^2, g cos(zeta) tan(delta), 0 without Coulomb friction
    h_dry: float         # m, numerics.dry_ratio x H
    k_switch: str        # "monotone" or "sign" (physics.k_switch)

    @classmethod
    def from_scenario(cls, d: dict, scale: float) -> Physics:
        """``d``: the scenario as nested dicts (Scenario.to_dict()), ``scale`` its depth scale H (m);
        as chute::physics_of."""
        ph, mat = d["physics"], d["material"]
        radians = lambda deg: deg * math.pi / 180.0  # noqa: E731
        zeta, g = radians(d["channel"]["slope"]), ph["gravity"]
        model = ph["earth_pressure"]
        if model == "savage-hutter":  # K_act/pass = 2 sec^2(phi) (1 -/+ sqrt(1 - cos^2 phi sec^2 delta)) - 1
            phi, delta = radians(mat["internal_friction"]), radians(mat["bed_friction"])
            c = math.cos(phi) / math.cos(delta)
            root = math.sqrt(max(1.0 - c * c, 0.0))
            sec2 = 1.0 / (math.cos(phi) * math.cos(phi))
            k_act, k_pass = 2.0 * sec2 * (1.0 - root) - 1.0, 2.0 * sec2 * (1.0 + root) - 1.0
        elif model == "hydrostatic":
            k_act = k_pass = 1.0
        else:  # a number: a fixed K
            k_act = k_pass = float(model)
        g_along = friction = 0.0
        if ph["net_driving"]:
            g_along = g * math.sin(zeta)
            if ph["friction"] == "coulomb":
                friction = g * math.cos(zeta) * math.tan(radians(mat["bed_friction"]))
        return cls(k_act, k_pass, g * math.cos(zeta), g_along, friction, d["numerics"]["dry_ratio"] * scale,
                   ph["k_switch"])

    # the K rule (SavageHutter::rise, extends, extends_at_centre)
    def rise(self, h_j, u_j, h_next, u_next):
        """Velocity rise across [x_j, x_j+1]: u_j+1 - u_j between wet cells; at a dry front +1 where the
        wet cell moves into the dry one, else -1; 0 between two dry cells."""
        wet, wet_next = h_j > self.h_dry, h_next > self.h_dry
        spreading = np.where(wet, np.where(u_j > 0.0, 1.0, -1.0), np.where(u_next < 0.0, 1.0, -1.0))
        return np.where(wet & wet_next, u_next - u_j, np.where(wet | wet_next, spreading, 0.0))

    def extends(self, d_left, d, d_right):
        """K active in a control volume: "sign", d > 0; "monotone", also both neighbours' rises > 0."""
        if self.k_switch == "monotone":
            return (d > 0.0) & (d_left > 0.0) & (d_right > 0.0)
        return d > 0.0

    def extends_at_centre(self, d_left, d_right):
        """The same at a centre: "monotone", rises on both sides; "sign", their sum > 0."""
        if self.k_switch == "monotone":
            return (d_left > 0.0) & (d_right > 0.0)
        return d_left + d_right > 0.0


class NocReference:
    """One NOC time step on padded arrays h, m, u (cell j at index GHOSTS + j), as CentralScheme::step.

    The work arrays persist between steps, as the C++ members do (a few entries at the very ends are
    never written and stay zero)."""

    def __init__(self, physics: Physics, cells: int, dx: float, limiter: str, upstream: str, downstream: str):
        if upstream not in ("wall", "outflow") or downstream not in ("wall", "outflow"):
            raise NotImplementedError("the reference has walls and outflow ends only (no silo gate)")
        self.sh, self.n, self.dx, self.slope = physics, cells, dx, LIMITERS[limiter]
        self.upstream, self.downstream = upstream, downstream
        p = cells + 2 * GHOSTS
        for name in ("dh", "dm", "hp", "up", "flux", "hs", "ms", "dhs", "dms", "phi", "held"):
            setattr(self, name, np.zeros(p))
        self.beta_active = physics.k_active * physics.g_normal
        self.beta_passive = physics.k_passive * physics.g_normal

    # 1. ghost cells (boundary.hpp, fill_ghosts)
    def wall_rise(self, h, end, upstream):
        """Depth rise per cell of the balanced state a wall's ghosts continue (CentralScheme::wall_rise):
        the interior's rise at the wall, clamped to what static friction holds for K in [K_act, K_pass]."""
        if end != "wall":
            return 0.0
        sh, g, n = self.sh, GHOSTS, self.n
        edge = g if upstream else g + n - 1
        if h[edge] <= sh.h_dry:
            return 0.0
        rise = h[edge + 1] - h[edge] if upstream else h[edge] - h[edge - 1]
        pushed, held = sh.g_along - sh.friction, sh.g_along + sh.friction
        lo = pushed / (self.beta_passive if pushed >= 0.0 else self.beta_active)
        hi = held / (self.beta_active if held >= 0.0 else self.beta_passive)
        return min(max(rise, min(lo, hi) * self.dx), max(lo, hi) * self.dx)

    def fill_ghosts(self, h, m, u, rise_up, rise_down):
        g, end = GHOSTS, GHOSTS + self.n
        for k in range(g):
            lo, lo_in = g - 1 - k, (g + k if self.upstream == "wall" else g)
            hi, hi_in = end + k, (end - 1 - k if self.downstream == "wall" else end - 1)
            if self.upstream == "wall":
                h[lo], m[lo], u[lo] = max(h[lo_in] + -1.0 * (2 * k + 1) * rise_up, 0.0), -m[lo_in], -u[lo_in]
            else:
                h[lo], m[lo], u[lo] = h[lo_in], m[lo_in], u[lo_in]
            if self.downstream == "wall":
                h[hi], m[hi], u[hi] = max(h[hi_in] + 1.0 * (2 * k + 1) * rise_down, 0.0), -m[hi_in], -u[hi_in]
            else:
                h[hi], m[hi], u[hi] = h[hi_in], m[hi_in], u[hi_in]

    # 2. predictor, and the static hold of the interfaces x_{i+1/2}
    def predictor(self, h, m, u, dt, lam):
        sh, dx, L = self.sh, self.dx, self.slope
        c, left, right = slice(1, -1), slice(0, -2), slice(2, None)  # cells i, i-1, i+1
        # the driving force per unit mass g sin - K g cos dh/dx over K in [K_act, K_pass] spans [lo, hi]
        act, pas = sh.k_active * sh.g_normal / dx, sh.k_passive * sh.g_normal / dx
        rise = h[right] - h[c]
        lo = sh.g_along - _max(act * rise, pas * rise)
        hi = sh.g_along - _min(act * rise, pas * rise)
        # held when friction, against the least driving force of the range, brings both cells to rest
        # within the step (stops); two dry cells at rest exchange nothing
        least = np.where(lo > 0.0, lo, np.where(hi < 0.0, -hi, 0.0))
        stoppable = (sh.friction - least) * dt  # m/s friction can take beyond it
        stops = (np.abs(m[c]) <= stoppable * h[c]) & (np.abs(m[right]) <= stoppable * h[right])
        rest = (m[c] == 0.0) & (m[right] == 0.0)
        dry = (h[c] <= sh.h_dry) & (h[right] <= sh.h_dry)
        self.held[c] = np.where((rest & dry) | (stops & (stoppable >= 0.0)), 1.0, 0.0)
        # limited differences of the cell averages; zero next to a dry cell (first order at a front)
        wet = np.where((h[left] > sh.h_dry) & (h[right] > sh.h_dry), 1.0, 0.0)
        self.dh[c] = wet * L(h[c] - h[left], h[right] - h[c])
        self.dm[c] = wet * L(m[c] - m[left], m[right] - m[c])
        dh, dm = self.dh[c], self.dm[c]
        # K at the centre from the velocity rises on its two sides (extends_at_centre)
        extends = sh.extends_at_centre(sh.rise(h[left], u[left], h[c], u[c]), sh.rise(h[c], u[c], h[right], u[right]))
        beta = np.where(extends, self.beta_active, self.beta_passive)
        # w^{n+1/2} = w - (lambda/2) A(w) w' + (dt/2) s, friction over dt/2
        h_half = np.maximum(h[c] - 0.5 * lam * dm, 0.0)
        m_trial = m[c] - 0.5 * lam * ((beta * h[c] - u[c] * u[c]) * dh + 2.0 * u[c] * dm) + 0.5 * dt * sh.g_along * h[c]
        m_half = np.where(h_half > sh.h_dry, _friction(m_trial, 0.5 * dt * sh.friction * h[c]), 0.0)
        self.hp[c] = h_half
        self.up[c] = m_half / np.maximum(h_half, sh.h_dry)
        self.flux[c] = lam * m_half  # mass through the centre x_i over the step, per dx

    def hold_ends(self, m):
        """A wall holds what it pushes into (CentralScheme::hold_ends)."""
        sh = self.sh
        for end, k, into in ((self.upstream, GHOSTS - 1, -1.0), (self.downstream, GHOSTS + self.n - 1, 1.0)):
            if end == "wall":
                self.held[k] = 1.0 if (m[k] == 0.0 and m[k + 1] == 0.0 and into * sh.g_along >= -sh.friction) else 0.0

    def mirror_predicted(self, edge, outward, rise):
        """Half-step ghosts: depth mirrored about the balanced profile, u and the mass flux odd."""
        for k in range(1, GHOSTS):
            ghost, image = edge + outward * k, edge - outward * (k - 1)
            self.hp[ghost] = max(self.hp[image] + float(outward) * (2 * k - 1) * rise, 0.0)
            self.up[ghost], self.flux[ghost] = -self.up[image], -self.flux[image]

    def mirror_staggered(self, wall_cell, outward, rise):
        self.ms[wall_cell] = 0.0
        ghost, image = wall_cell + outward, wall_cell - outward
        self.hs[ghost], self.ms[ghost] = max(self.hs[image] + float(outward) * 2 * rise, 0.0), -self.ms[image]

    # 3. staggered corrector over [x_k, x_k+1], k = 1 .. n + 2 GHOSTS - 3
    def staggered_depth(self, h, k):
        k1 = slice(k.start + 1, k.stop + 1)
        return 0.5 * (h[k] + h[k1]) + 0.125 * (self.dh[k] - self.dh[k1]) - (self.flux[k1] - self.flux[k])

    def corrector(self, h, m, u, dt, lam):
        sh = self.sh
        k = slice(1, self.n + 2 * GHOSTS - 2)
        km, k1, k2 = slice(0, self.n + 2 * GHOSTS - 3), slice(2, self.n + 2 * GHOSTS - 1), slice(3, self.n + 2 * GHOSTS)
        hs = self.staggered_depth(h, k)
        if np.any(hs < 0.0):
            self.hs[k] = hs
            self.keep_staggered_depth_positive(h, 1, self.n + 2 * GHOSTS - 2)
            hs = self.staggered_depth(h, k)
        self.hs[k] = hs
        hp, up, flux, dm = self.hp, self.up, self.flux, self.dm
        hbar = 0.5 * (hp[k] + hp[k1])
        # one K per control volume from the rises across it and its two neighbours (Staggered::extends)
        extends = sh.extends(sh.rise(h[km], u[km], h[k], u[k]), sh.rise(h[k], u[k], h[k1], u[k1]),
                             sh.rise(h[k1], u[k1], h[k2], u[k2]))
        beta = np.where(extends, self.beta_active, self.beta_passive)
        # average of the reconstruction - advective flux difference - K g cos hbar dh + gravity
        trial = (0.5 * (m[k] + m[k1]) + 0.125 * (dm[k] - dm[k1]) - (flux[k1] * up[k1] - flux[k] * up[k])
                 - lam * beta * hbar * (hp[k1] - hp[k]) + dt * sh.g_along * hbar)
        m_star = _friction(trial, dt * sh.friction * 0.5 * (hp[k] + hp[k1]))
        self.ms[k] = np.where(np.maximum(hs, 0.0) > sh.h_dry, m_star, 0.0)

    def keep_staggered_depth_positive(self, h, first, last):
        """Scale the outgoing centre fluxes of a staggered cell that would go negative (sequential)."""
        dh, flux, hs = self.dh, self.flux, self.hs
        for _ in range(last - first + 1):
            changed = False
            for k in range(first, last):
                if hs[k] >= 0.0:
                    continue
                content = 0.5 * (h[k] + h[k + 1]) + 0.125 * (dh[k] - dh[k + 1])
                inflow = max(flux[k], 0.0) + max(-flux[k + 1], 0.0)
                out = max(-flux[k], 0.0) + max(flux[k + 1], 0.0)
                scale = min(max((max(content, 0.0) + inflow) / out, 0.0), 1.0) if out > 0.0 else 0.0
                if flux[k] < 0.0:
                    flux[k] *= scale
                if flux[k + 1] > 0.0:
                    flux[k + 1] *= scale
                for j in range(max(first, k - 1), min(last - 1, k + 1) + 1):
                    hs[j] = 0.5 * (h[j] + h[j + 1]) + 0.125 * (dh[j] - dh[j + 1]) - (flux[j + 1] - flux[j])
                hs[k] = max(hs[k], 0.0)
                changed = True
            if not changed:
                break

    # 4. back to the cell centres
    def project(self, h, m, u, dt):
        sh, L, g, n = self.sh, self.slope, GHOSTS, self.n
        k, km, kp = slice(g - 1, g + n), slice(g - 2, g + n - 1), slice(g, g + n + 1)  # k, k-1, k+1
        hs, ms = self.hs, self.ms
        wet = np.where((hs[km] > sh.h_dry) & (hs[kp] > sh.h_dry), 1.0, 0.0)  # first order at a dry front
        self.dhs[k] = wet * L(hs[k] - hs[km], hs[kp] - hs[k])
        self.dms[k] = wet * L(ms[k] - ms[km], ms[kp] - ms[k])
        # mass through x_{k+1/2}: right half of staggered cell k, less what was there, plus what left
        # through the centre x_{k+1}
        through = 0.5 * hs[k] + 0.125 * self.dhs[k] - (0.5 * h[kp] - 0.125 * self.dh[kp]) + self.flux[kp]
        # no mass against the flow where both neighbours move the same way (or one rests: |u| at most
        # what friction takes in a step); into a resting wet cell at least the upwind flux lambda m
        stop = dt * sh.friction
        down = (u[k] >= -stop) & (u[kp] >= -stop) & (u[k] + u[kp] > 0.0)
        up = (u[k] <= stop) & (u[kp] <= stop) & (u[k] + u[kp] < 0.0)
        lam = dt / self.dx
        into_rest_down = np.where((np.abs(u[kp]) <= stop) & (h[kp] > sh.h_dry), lam * m[k], 0.0)
        into_rest_up = np.where((np.abs(u[k]) <= stop) & (h[k] > sh.h_dry), lam * m[kp], 0.0)
        along = np.where(down, np.maximum(through, into_rest_down), np.where(up, np.minimum(through, into_rest_up), through))
        self.phi[k] = np.where(self.held[k] != 0.0, 0.0, along)
        if self.upstream == "wall":
            self.phi[g - 1] = 0.0
        if self.downstream == "wall":
            self.phi[g + n - 1] = 0.0
        i, im = slice(g, g + n), slice(g - 1, g + n - 1)
        h_new = h.copy()
        h_new[i] = h[i] - (self.phi[i] - self.phi[im])
        if np.any(h_new[i] < 0.0):
            self.keep_depth_positive(h, h_new, g, g + n)
        return self.commit(h, u, h_new, dt)

    def commit(self, h, u, h_new, dt):
        """The new momentum and velocity (CentralScheme::commit); returns (h_new, m_new, CFL speed)."""
        sh, g, n, ms, dms, held = self.sh, GHOSTS, self.n, self.ms, self.dms, self.held
        i, im = slice(g, g + n), slice(g - 1, g + n - 1)
        beta_max = max(sh.k_active, sh.k_passive) * sh.g_normal
        # Riemann invariants u +/- 2 sqrt(beta_max h) of the old state on cells -2 .. n+1
        s = slice(g - 2, g + n + 2)
        upper, lower = np.zeros_like(h), np.zeros_like(h)
        c2 = 2.0 * np.sqrt(beta_max * h[s])
        upper[s], lower[s] = u[s] + c2, u[s] - c2
        gain = dt * abs(sh.g_along)  # the most gravity can add in a step
        # momentum: average of the staggered reconstruction, 0 between two held interfaces and on dry cells
        m_cell = np.where(held[im] * held[i] != 0.0, 0.0, 0.5 * (ms[im] + ms[i]) + 0.125 * (dms[im] - dms[i]))
        m_new = np.zeros_like(h)
        m_new[i] = np.where(h_new[i] > sh.h_dry, m_cell + 0.0, 0.0)  # + 0: no gate momentum
        # bounds over the stencil i-2 .. i+2 (std::max({...}): pairwise, left to right), plus gravity
        at = lambda a, o: a[g + o:g + n + o]  # noqa: E731
        hi = _max(_max(_max(_max(at(upper, -2), at(upper, -1)), at(upper, 0)), at(upper, 1)), at(upper, 2)) + gain
        lo = _min(_min(_min(_min(at(lower, -2), at(lower, -1)), at(lower, 0)), at(lower, 1)), at(lower, 2)) - gain
        # the new state inside u + 2c <= hi, u - 2c >= lo: the speed reduced, never reversed
        c2 = 2.0 * np.sqrt(beta_max * h_new[i])
        v = m_new[i] / _max(h_new[i], sh.h_dry)
        bounded = np.where(v > 0.0, _min(v, _max(hi - c2, 0.0)), _max(v, _min(lo + c2, 0.0)))
        m_new[i] = np.where(bounded == v, m_new[i], bounded * h_new[i])
        u[i] = m_new[i] / _max(h_new[i], sh.h_dry)
        # CFL speed |u| + sqrt(beta_max h), single-precision square root as in CentralScheme::commit
        c = np.sqrt((beta_max * h_new[i]).astype(np.float32)).astype(np.float64)
        return h_new, m_new, float(np.max(np.abs(u[i]) + c))

    def keep_depth_positive(self, h, h_new, first, end):
        phi = self.phi
        for _ in range(end - first + 1):
            changed = False
            for i in range(first, end):
                if h_new[i] >= 0.0:
                    continue
                inflow = max(phi[i - 1], 0.0) + max(-phi[i], 0.0)
                out = max(-phi[i - 1], 0.0) + max(phi[i], 0.0)
                scale = min(max((h[i] + inflow) / out, 0.0), 1.0) if out > 0.0 else 0.0
                if phi[i - 1] < 0.0:
                    phi[i - 1] *= scale
                if phi[i] > 0.0:
                    phi[i] *= scale
                for j in range(max(first, i - 1), min(end - 1, i + 1) + 1):
                    h_new[j] = h[j] - (phi[j] - phi[j - 1])
                h_new[i] = max(h_new[i], 0.0)
                changed = True
            if not changed:
                break

    def step(self, h, m, u, dt):
        """Advances (h, m, u) by dt; returns the new (h, m) (u in place) and the largest wave speed."""
        g, n = GHOSTS, self.n
        lam = dt / self.dx
        rise_up, rise_down = self.wall_rise(h, self.upstream, True), self.wall_rise(h, self.downstream, False)
        self.fill_ghosts(h, m, u, rise_up, rise_down)
        self.predictor(h, m, u, dt, lam)
        self.hold_ends(m)
        if self.upstream == "wall":
            self.mirror_predicted(g, -1, rise_up)
        if self.downstream == "wall":
            self.mirror_predicted(g + n - 1, +1, rise_down)
        self.corrector(h, m, u, dt, lam)
        if self.upstream == "wall":
            self.mirror_staggered(g - 1, -1, rise_up)
        if self.downstream == "wall":
            self.mirror_staggered(g + n - 1, +1, rise_down)
        return self.project(h, m, u, dt)


def initial_state(d: dict):
    """Padded h, m, u and dx from the scenario's ``initial`` table (simulation.hpp, initial_state)."""
    n, ini = d["numerics"]["cells"], d["initial"]
    h_dry = d["numerics"]["dry_ratio"] * depth_scale(d)
    dx = d["channel"]["length"] / n
    x = (np.arange(n) + 0.5) * dx
    h0 = np.zeros(n)
    u0 = np.zeros(n)
    if ini["kind"] == "dam-break":
        h0 = np.where(x < ini["position"], ini["depth_left"], ini["depth_right"])
        u0[:] = ini["velocity"]
    elif ini["kind"] == "block":
        inside = (x >= ini["from"]) & (x < ini["to"])
        h0 = np.where(inside, ini["depth"], 0.0)
        u0 = np.where(inside, ini["velocity"], 0.0)
    h, m, u = (np.zeros(n + 2 * GHOSTS) for _ in range(3))
    i = slice(GHOSTS, GHOSTS + n)
    h[i] = h0
    u[i] = np.where(h0 > h_dry, u0, 0.0)
    m[i] = h0 * u[i]
    return x, h, m, u, dx


def run(scenario):
    """Runs ``scenario`` (a chute.Scenario) to output.t_end with the numpy reference.

    Returns (x, h, u, steps): cell centres (m), depth (m) and velocity (m/s) at t_end, time steps taken.
    """
    d = scenario.to_dict()
    if d["inflow"]["materials"]:
        raise NotImplementedError("the reference has no material tracers")
    x, h, m, u, dx = initial_state(d)
    n, cfl = d["numerics"]["cells"], d["numerics"]["cfl"]
    # the run's depth scale includes the deepest initial cell (Simulation's constructor)
    sh = Physics.from_scenario(d, depth_scale(d, float(np.max(h[GHOSTS:GHOSTS + n]))))
    scheme = NocReference(sh, n, dx, d["numerics"]["limiter"], d["boundary"]["upstream"], d["boundary"]["downstream"])
    times = list(scenario.snapshot_times)  # output.times, output.every and t_end, merged as the C++ does
    i = slice(GHOSTS, GHOSTS + n)
    # the first CFL speed in double precision (CentralScheme::measure)
    beta_max = max(sh.k_active, sh.k_passive) * sh.g_normal
    speed = float(np.max(np.abs(u[i]) + np.sqrt(beta_max * np.maximum(h[i], 0.0))))
    t, steps, nxt = 0.0, 0, 0
    if times[0] <= 0.0:
        nxt = 1
    while nxt < len(times):
        target = times[nxt]
        if not math.isfinite(speed):
            raise FloatingPointError(f"non-finite wave speed at t = {t} s after {steps} steps")
        dt = cfl * dx / speed if speed > 0.0 else target - t
        lands = t + dt >= target * (1.0 - 1e-14) or dt >= target - t
        if lands:
            dt = target - t
        h, m, speed = scheme.step(h, m, u, dt)
        t = target if lands else t + dt
        steps += 1
        if lands:
            nxt += 1
    return x, h[i].copy(), u[i].copy(), steps
