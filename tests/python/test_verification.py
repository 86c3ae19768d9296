"""Verification through the Python API, against exact solutions written here independently of
chute/exact.hpp (numpy only): Stoker's dam break and a smooth simple wave in the shallow-water limit
with their observed orders for every limiter, and a layer stopping under Coulomb friction.
The C++ suite covers more (docs/verification.md); these check the same numbers reach Python."""

import math

import numpy as np
import pytest

import chute

G = 9.81
LIMITERS = chute.limiter_names()


def shallow_water(cells, limiter, t_end, **extra):
    values = {
        "channel.length": 1.0, "channel.slope": 0.0, "physics.earth_pressure": "hydrostatic",
        "physics.friction": "none", "boundary.upstream": "outflow", "boundary.downstream": "outflow",
        "numerics.cells": cells, "numerics.limiter": limiter, "output.t_end": t_end, "output.times": [t_end],
    }
    values.update(extra)
    return chute.Scenario.default().with_values(values)


def stoker(hl, hr, x, t, x0):
    """Stoker's wet dam break: h_m by bisection on u_m(fan) = u_m(shock), then the wave pattern."""
    cl = math.sqrt(G * hl)

    def mismatch(hm):  # (2 (c_l - c_m)) - (h_m - h_r) sqrt(g/2 (1/h_m + 1/h_r)): decreasing in h_m
        return 2 * (cl - math.sqrt(G * hm)) - (hm - hr) * math.sqrt(0.5 * G * (1 / hm + 1 / hr))

    lo, hi = hr, hl
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mismatch(mid) > 0 else (lo, mid)
    hm = 0.5 * (lo + hi)
    um = 2 * (cl - math.sqrt(G * hm))
    s = hm * um / (hm - hr)
    xi = (x - x0) / t
    fan = (2 * cl - xi) ** 2 / (9 * G)
    return np.where(xi < -cl, hl, np.where(xi <= um - math.sqrt(G * hm), fan, np.where(xi < s, hm, hr)))


def cell_averages(f, n, length=1.0, samples=64):
    """Cell averages of f(x) by the midpoint rule with `samples` points a cell."""
    dx = length / n
    x = (np.arange(n * samples) + 0.5) * dx / samples
    return f(x).reshape(n, samples).mean(axis=1)


def orders(errors):
    return [math.log2(a / b) for a, b in zip(errors, errors[1:])]


@pytest.mark.parametrize("limiter", LIMITERS)
def test_stoker_dam_break_first_order_in_l1(limiter):
    t, errors = 0.1, []
    for n in (100, 200, 400, 800):
        sc = shallow_water(n, limiter, t, **{"initial.kind": "dam-break", "initial.position": 0.5,
                                             "initial.depth_left": 1.0, "initial.depth_right": 0.5})
        r = chute.run(sc)
        exact = cell_averages(lambda x: stoker(1.0, 0.5, x, t, 0.5), n)
        errors.append(np.abs(r.h[-1] - exact).sum() / n)
    p = orders(errors)
    print(f"[ stoker {limiter} ] L1 {errors} orders {p}")
    assert all(b < a for a, b in zip(errors, errors[1:]))
    # a captured shock: first order over the last two refinements, 200 -> 800 cells (superbee's single
    # orders swing, 1.26 then 0.82, as the invariant-domain bound trims its overshoots)
    assert math.log2(errors[1] / errors[3]) / 2 > 0.9


def simple_wave(x, t, h_inf=1.0, amplitude=0.1, width=0.1, crest=0.4):
    """2-simple wave: u - 2c uniform, c(x, t) = c0(xi) on x = xi + (3 c0(xi) - 2 c_inf) t (Newton in xi)."""
    ci = math.sqrt(G * h_inf)
    c0 = lambda xi: ci * (1 + amplitude * np.exp(-(((xi - crest) / width) ** 2)))  # noqa: E731
    dc0 = lambda xi: c0(xi) - ci  # times -2 (xi - crest) / width^2 below  # noqa: E731
    xi = x - ci * t
    for _ in range(60):
        f = xi + (3 * c0(xi) - 2 * ci) * t - x
        df = 1 + 3 * t * dc0(xi) * (-2 * (xi - crest) / width**2)
        xi = xi - f / df
    c = c0(xi)
    return c * c / G, 2 * (c - ci)


@pytest.mark.parametrize("limiter", LIMITERS)
def test_smooth_simple_wave_second_order(limiter):
    # c0' is largest at xi - crest = w / sqrt 2: breaking at w / (3 sqrt(2) e^-1/2 A c_inf) = 0.124 s
    t, errors = 0.06, []
    for n in (200, 400, 800, 1600):
        h0 = cell_averages(lambda x: simple_wave(x, 0.0)[0], n, samples=8)
        m0 = cell_averages(lambda x: np.prod(simple_wave(x, 0.0), axis=0), n, samples=8)
        r = chute.run(shallow_water(n, limiter, t), h=h0, u=m0 / h0)
        exact = cell_averages(lambda x: simple_wave(x, t)[0], n, samples=8)
        errors.append(np.abs(r.h[-1] - exact).sum() / n)
    p = orders(errors)
    print(f"[ simple wave {limiter} ] L1 {errors} orders {p}")
    # measured in C++ on the same wave: woodward 2.1-2.3, van Leer 2.1, minmod 1.8-1.9, superbee 1.8-2.0
    assert min(p) > (1.8 if limiter in ("woodward", "vanleer") else 1.7)


@pytest.mark.parametrize("slope", [0.0, 15.0])
def test_layer_stops_at_the_analytic_time(slope):
    delta = 22.0
    a = G * math.cos(math.radians(slope)) * (math.tan(math.radians(delta)) - math.tan(math.radians(slope)))
    u0, t_stop = 1.0, 1.0 / a
    times = [0.25 * t_stop, 0.5 * t_stop, 0.9 * t_stop, 1.5 * t_stop]
    sc = chute.Scenario.default().with_values({
        "channel.length": 2.0, "channel.slope": slope, "material.bed_friction": delta,
        "boundary.upstream": "outflow", "boundary.downstream": "outflow", "inflow.volume": 0.0,
        "initial.kind": "block", "initial.from": 0.0, "initial.to": 2.0, "initial.depth": 0.01,
        "initial.velocity": u0, "numerics.cells": 200, "output.t_end": 2.0 * t_stop, "output.times": times,
    })
    r = chute.run(sc)
    for k, t in enumerate(times[:3]):
        assert r.u[k] == pytest.approx(u0 - a * t, rel=1e-12)
    assert np.all(r.u[3:] == 0.0)
    assert r.stop_time <= t_stop + 0.01  # the series spacing (5 ms) plus one step
