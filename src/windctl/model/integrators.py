"""Fixed-step integrators compiled from the plant's CasADi function.

``rk4_step(plant, dt, substeps)`` returns a CasADi Function ``(x, u, d, p) -> x_next`` that
advances the plant by ``dt`` with ``substeps`` classical Runge-Kutta steps, inputs and
disturbances held constant (zero-order hold). ``rollout(step, n)`` maps it over ``n`` samples in
one call (``Function.mapaccum``), which removes the Python call overhead from the loop.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from ..errors import InputError
from .plant import plant_cache

__all__ = ["rk4", "rk4_step", "rollout", "simulate_open_loop"]


def rk4(f: Any, x: Any, h: float, substeps: int, *args: Any) -> Any:
    """``substeps`` classical Runge-Kutta steps of length ``h`` of ``x' = f(x, *args)`` (arguments held).

    Works on CasADi symbols and on NumPy arrays; the one RK4 of the package (plant steps, the
    NMPC prediction model, the EKF, the simulation's sample function).
    """
    for _ in range(substeps):
        k1 = f(x, *args)
        k2 = f(x + h / 2 * k1, *args)
        k3 = f(x + h / 2 * k2, *args)
        k4 = f(x + h * k3, *args)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def rk4_step(plant: Any, dt: float, substeps: int = 1, *, frozen: tuple[str, ...] = (),
             name: str = "rk4") -> ca.Function:
    """A CasADi Function advancing ``plant`` by ``dt`` seconds.

    Parameters
    ----------
    plant : Plant
    dt : float
        Step [s] > 0.
    substeps : int
        RK4 sub-steps per ``dt`` (>= 1).
    frozen : tuple of str
        States held at their initial value (their derivative is set to zero), e.g.
        ``("rotor_speed",)`` for the fixed-speed experiments of the paper's Fig. 8.
    name : str
        Name of the CasADi Function.

    The Function is cached on the plant per ``(dt, substeps, frozen, name)``.
    """
    if not (dt > 0):
        raise InputError("dt", dt, "a step > 0 s")
    if not (isinstance(substeps, int) and substeps >= 1):
        raise InputError("substeps", substeps, "an integer >= 1")
    held = [plant.states.index(n) for n in frozen]
    key = ("rk4", float(dt), substeps, tuple(held), name)
    cache = plant_cache(plant)
    if key in cache:
        return cache[key]
    x = ca.MX.sym("x", len(plant.states))
    u = ca.MX.sym("u", len(plant.inputs))
    d = ca.MX.sym("d", len(plant.disturbances))
    p = ca.MX.sym("p", len(plant.parameters))
    h = dt / substeps
    mask = ca.DM.ones(len(plant.states))
    for i in held:
        mask[i] = 0

    def f(x_: Any, u_: Any, d_: Any, p_: Any) -> Any:
        return plant.f(x_, u_, d_, p_) * mask if held else plant.f(x_, u_, d_, p_)
    xk = rk4(f, x, h, substeps, u, d, p)
    F = ca.Function(name, [x, u, d, p], [xk], ["x", "u", "d", "p"], ["x_next"])
    cache[key] = F
    return F


def rollout(step: ca.Function, n: int) -> ca.Function:
    """``step`` accumulated over ``n`` samples: ``(x0, U, D, p) -> X`` (states after each sample).

    ``U`` and ``D`` have one column per sample; ``p`` is shared.
    """
    return step.mapaccum("rollout", n, [0], [0])


def simulate_open_loop(plant: Any, x0: Any, u: Any, d: Any, t_final: float, dt: float, *, substeps: int = 1,
                       p: Any = None, frozen: tuple[str, ...] = ()) -> tuple[Any, Any]:
    """Integrate with constant ``u`` and ``d``; returns ``(time, states)`` arrays (states: samples x states)."""
    import numpy as np

    n = int(round(t_final / dt))
    step = rk4_step(plant, dt, substeps, frozen=frozen)
    roll = rollout(step, n)
    p = plant.parameter_vector() if p is None else p
    U = np.tile(np.asarray(u, dtype=float).reshape(-1, 1), (1, n))
    D = np.tile(np.asarray(d, dtype=float).reshape(-1, 1), (1, n))
    X = np.asarray(roll(x0, U, D, p))
    t = dt * np.arange(n + 1)
    return t, np.vstack([np.asarray(x0, dtype=float).reshape(1, -1), X.T])
