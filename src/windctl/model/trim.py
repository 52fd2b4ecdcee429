"""Steady operating points of the azimuth-averaged plant.

The exact plant is periodic in azimuth (``cos(N phi)`` lift harmonics, per-blade gravity), so
a "steady" point is defined on the azimuth average: ``mean_j f(x(phi_j), u, d, p) = 0`` over
``n`` equally spaced azimuths (8 by default, which removes harmonics 1..7 exactly). Actuator
states equal their commands, velocities of the structure are zero, and the unknowns are the
inflow states, the structural displacements, the drivetrain twist and one of rotor speed,
collective pitch and generator torque.

The nonlinear equations are solved by Newton's method with CasADi Jacobians and a
backtracking line search, started from the paper's closed-form equilibrium (eq. 7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import casadi as ca
import numpy as np

from ..errors import InputError, SolverError, check_finite
from .newton import damped_newton
from .plant import plant_cache

if TYPE_CHECKING:
    from .params import RotorParams
    from .plant import OperatingPoint, Plant

__all__ = ["trim_plant", "optimal_tsr", "averaged_functions"]

Unknown = Literal["generator_torque", "pitch", "rotor_speed"]


def averaged_functions(plant: "Plant", n_samples: int = 8) -> tuple[ca.Function, ca.Function]:
    """CasADi Functions ``(x, u, d, p) -> mean f`` and ``-> mean h`` over ``n_samples`` azimuths."""
    key = ("avg", n_samples)
    cache = plant_cache(plant)
    if key in cache:
        return cache[key]
    X = ca.MX.sym("x", len(plant.states))
    U = ca.MX.sym("u", len(plant.inputs))
    D = ca.MX.sym("d", len(plant.disturbances))
    P = ca.MX.sym("p", len(plant.parameters))
    ia = plant.states.index("azimuth")
    fs, hs = 0, 0
    for j in range(n_samples):
        xj = ca.vertcat(X[:ia], X[ia] + 2 * math.pi * j / n_samples, X[ia + 1:])
        fs = fs + plant.f(xj, U, D, P)
        hs = hs + plant.h(xj, U, D, P)
    F = ca.Function("f_avg", [X, U, D, P], [fs / n_samples], ["x", "u", "d", "p"], ["xdot"])
    H = ca.Function("h_avg", [X, U, D, P], [hs / n_samples], ["x", "u", "d", "p"], ["y"])
    cache[key] = (F, H)
    return F, H


@dataclass
class _Problem:
    unknown_states: list[int]
    equations: list[int]
    residual: ca.Function  # (z, x_fixed, u_fixed, d, p) -> r
    jacobian: ca.Function
    assemble: ca.Function  # (z, x_fixed, u_fixed) -> (x, u)


def _problem(plant: "Plant", unknown: Unknown, n_samples: int) -> _Problem:
    cache = plant_cache(plant)
    key = ("trim", unknown, n_samples)
    if key in cache:
        return cache[key]
    F, _ = averaged_functions(plant, n_samples)
    st = plant.states
    names = st.names
    unknown_states = [i for i, n in enumerate(names)
                      if n.startswith("inflow_") or n in ("shaft_twist", "tower_fa_displacement", "tower_ss_displacement")]
    # the twist rate Omega - omega_gen / n is identically zero once generator_speed = n Omega below,
    # so the shaft twist is fixed by the generator-speed equation (the torque balance), not its own
    eq_names = [n for n in names if n.startswith("inflow_") or n in (
        "rotor_speed", "generator_speed", "tower_fa_velocity", "tower_ss_velocity")]
    equations = [st.index(n) for n in eq_names]
    nz = len(unknown_states) + 1
    if nz != len(equations):  # pragma: no cover - guarded by the plant's state layout
        raise SolverError(f"trim problem is not square: {nz} unknowns, equations {eq_names}")
    z = ca.MX.sym("z", nz)
    xf = ca.MX.sym("xf", len(st))
    uf = ca.MX.sym("uf", len(plant.inputs))
    D = ca.MX.sym("d", len(plant.disturbances))
    P = ca.MX.sym("p", len(plant.parameters))
    x = [xf[i] for i in range(len(st))]
    u = [uf[i] for i in range(len(plant.inputs))]
    for k, i in enumerate(unknown_states):
        x[i] = z[k]
    free = z[nz - 1]
    if unknown == "generator_torque":
        u[plant.inputs.index("generator_torque_command")] = free
    elif unknown == "pitch":
        for n in plant.inputs.names:
            if n.startswith("pitch_command") and not n.startswith("pitch_command_cyclic"):
                u[plant.inputs.index(n)] = free
    else:
        x[st.index("rotor_speed")] = free
    # consistency of dependent states with (possibly unknown) inputs and rotor speed
    U = ca.vertcat(*u)
    for n in names:
        if n.startswith("pitch_rate"):
            x[st.index(n)] = 0
        elif n.startswith("pitch"):
            x[st.index(n)] = U[plant.inputs.index(n.replace("pitch", "pitch_command", 1))]
        elif n == "generator_torque":
            x[st.index(n)] = U[plant.inputs.index("generator_torque_command")]
        elif n in ("tower_fa_velocity", "tower_ss_velocity"):
            x[st.index(n)] = 0
    if "generator_speed" in st:
        x[st.index("generator_speed")] = x[st.index("rotor_speed")] * float(plant.spec.drivetrain.gearbox_ratio)
    X = ca.vertcat(*x)
    fx = F(X, U, D, P)
    # scale equations to comparable magnitudes
    scale = [100.0 if n == "rotor_speed" else plant.radius if n in ("inflow_cos", "inflow_sin") else 1.0
             for n in eq_names]
    r = ca.vertcat(*[fx[i] * s for i, s in zip(equations, scale)])
    res = ca.Function("trim_res", [z, xf, uf, D, P], [r])
    jac = ca.Function("trim_jac", [z, xf, uf, D, P], [ca.jacobian(r, z)])
    asm = ca.Function("trim_asm", [z, xf, uf], [X, U])
    prob = _Problem(unknown_states, equations, res, jac, asm)
    cache[key] = prob
    return prob


def optimal_tsr(plant: "Plant", params: "RotorParams | None" = None, pitch: float | None = None,
                wind_speed: float = 8.0) -> tuple[float, float]:
    """The model's CP-optimal tip-speed ratio at ``pitch`` (default fine pitch), from eq. (7).

    Returns ``(tsr, cp)``. Cached per plant, parameter set (default: the plant's), pitch and
    wind speed, so :meth:`Plant.trim` and :func:`~windctl.linearize.schedule.trim_schedule`
    search it once.
    """
    from scipy.optimize import minimize_scalar

    pitch = plant.spec.limits.fine_pitch if pitch is None else pitch
    key = ("optimal_tsr", params or plant.params, float(pitch), float(wind_speed))
    cache = plant_cache(plant)
    try:
        if key in cache:
            return cache[key]
    except TypeError:  # unhashable parameter object: no caching
        cache, key = {}, None

    def neg_cp(lam: float) -> float:
        v = plant.axial_equilibrium(pitch, lam, params, wind_speed)["cp"]
        return -float(v) if np.isfinite(v) else 1.0

    res = minimize_scalar(neg_cp, bounds=(2.0, 16.0), method="bounded", options={"xatol": 1e-6})
    out = (float(res.x), -float(res.fun))
    cache[key] = out
    return out


def trim_plant(plant: "Plant", wind: float, *, rotor_speed: float | None = None, pitch: float | None = None,
               generator_torque: float | None = None, params: "RotorParams | None" = None,
               air_density: float | None = None, wind_direction: float = 0.0, shear_exponent: float = 0.0,
               azimuth_samples: int | None = None, tol: float = 1e-9) -> "OperatingPoint":
    """See :meth:`windctl.model.plant.Plant.trim`."""

    spec = plant.spec
    lim = spec.limits
    V = check_finite("wind", wind)
    if not (0.5 <= V <= 60.0):
        raise InputError("wind", wind, "a wind speed in [0.5, 60] m/s for trimming")
    n_s = azimuth_samples or 8
    p = plant.parameter_vector(params, air_density=air_density)
    d = plant.disturbance_vector(V, wind_direction=wind_direction, shear_exponent=shear_exponent)
    given = {k: v for k, v in (("rotor_speed", rotor_speed), ("pitch", pitch), ("generator_torque", generator_torque))
             if v is not None}
    for k, v in given.items():
        check_finite(k, v)
    if pitch is not None:
        plant.check_pitch(pitch)
    if rotor_speed is not None and not (0 < rotor_speed < 10 * lim.rated_rotor_speed):
        raise InputError("rotor_speed", rotor_speed, f"a rotor speed in (0, {10 * lim.rated_rotor_speed:.3g}) rad/s")
    n_gb = float(spec.drivetrain.gearbox_ratio)
    eff = float(spec.drivetrain.generator_efficiency)
    prm = params or plant.params

    if len(given) == 3:
        raise InputError("trim", "rotor_speed, pitch and generator_torque all given", "at most two of them")
    if len(given) == 0:
        tsr_opt, _ = optimal_tsr(plant, prm)
        omega = float(np.clip(tsr_opt * V / plant.radius, lim.min_rotor_speed, lim.rated_rotor_speed))
        op = _solve(plant, "generator_torque", V, d, p, prm, omega, lim.fine_pitch, None, n_s, tol)
        p_el = float(plant.outputs.as_dict(op.y)["electrical_power"])
        if p_el <= lim.rated_power * (1 + 1e-9):
            return _with_region(op, "below-rated")
        torque = lim.rated_power / (eff * n_gb * lim.rated_rotor_speed)
        op = _solve(plant, "pitch", V, d, p, prm, lim.rated_rotor_speed, None, torque, n_s, tol)
        return _with_region(op, "above-rated")
    if len(given) == 2:
        unknown: Unknown = next(k for k in ("generator_torque", "pitch", "rotor_speed") if k not in given)  # type: ignore[assignment]
    else:
        unknown = "generator_torque" if "generator_torque" not in given else "pitch"
        if unknown == "generator_torque":
            # one of rotor_speed/pitch given: fill the other from the schedule
            if rotor_speed is None:
                tsr_opt, _ = optimal_tsr(plant, prm, pitch)
                rotor_speed = float(np.clip(tsr_opt * V / plant.radius, lim.min_rotor_speed, lim.rated_rotor_speed))
            if pitch is None:
                pitch = lim.fine_pitch
        else:
            rotor_speed = lim.rated_rotor_speed if rotor_speed is None else rotor_speed
    return _solve(plant, unknown, V, d, p, prm, rotor_speed, pitch, generator_torque, n_s, tol)


def _with_region(op: "OperatingPoint", region: str) -> "OperatingPoint":
    from dataclasses import replace

    return replace(op, region=region)


def _solve(plant: "Plant", unknown: Unknown, V: float, d: np.ndarray, p: np.ndarray, prm: Any,
           omega: float | None, pitch: float | None, torque: float | None, n_s: int, tol: float) -> "OperatingPoint":
    from .plant import OperatingPoint

    spec = plant.spec
    lim = spec.limits
    st = plant.states
    prob = _problem(plant, unknown, n_s)
    xf = np.zeros(len(st))
    uf = np.zeros(len(plant.inputs))
    rho = float(p[0])
    # initial guess from the closed form
    om = omega if omega is not None else lim.rated_rotor_speed
    xf[st.index("rotor_speed")] = om
    lam = om * plant.radius / V
    pit_guess = pitch if pitch is not None else _pitch_guess(plant, prm, lam, V, rho, torque)
    a, thrust, tq_guess = _closed_form_point(plant, prm, pit_guess, lam, V, rho, om, torque)
    for n in plant.inputs.names:
        if n.startswith("pitch_command") and not n.startswith("pitch_command_cyclic"):
            uf[plant.inputs.index(n)] = pit_guess
    uf[plant.inputs.index("generator_torque_command")] = tq_guess
    z0 = []
    for i in prob.unknown_states:
        n = st.names[i]
        if n == "inflow_mean":
            z0.append(a * V)
        elif n == "tower_fa_displacement":
            z0.append(thrust / float(spec.tower.stiffness_fa))
        else:
            z0.append(0.0)
    if unknown == "generator_torque":
        z0.append(tq_guess)
        bounds = None
    elif unknown == "pitch":
        z0.append(pit_guess)
        bounds = (spec.pitch_actuator.min_angle, spec.pitch_actuator.max_angle)
    else:
        z0.append(om)
        bounds = (1e-3, 10 * lim.rated_rotor_speed)
    args = (xf, uf, d, p)
    sol = damped_newton(lambda zz: prob.residual(zz, *args),
                        lambda zz: (prob.residual(zz, *args), prob.jacobian(zz, *args)),
                        np.array(z0), tol=tol, last_bounds=bounds)
    z, res, it = sol.z, sol.residual, sol.iterations
    if not (res < max(tol * 1e3, 1e-7)):
        names = [st.names[i] for i in prob.unknown_states] + [unknown]
        raise SolverError(f"trim at wind {V:.3g} m/s did not converge: residual {res:.3g} after {it} iterations "
                          f"(unknowns {dict(zip(names, np.round(z, 5)))})")
    x, u = prob.assemble(z, xf, uf)
    x = np.asarray(x).ravel()
    u = np.asarray(u).ravel()
    _, H = averaged_functions(plant, n_s)
    y = np.asarray(H(x, u, d, p)).ravel()
    if unknown == "pitch":
        plant.check_pitch(float(z[-1]))
    return OperatingPoint(x=x, u=u, d=d, p=p, y=y, wind_speed=V, region="given", residual=res)


def _closed_form_point(plant: "Plant", prm: Any, pitch: float, lam: float, V: float, rho: float, omega: float,
                       torque: float | None) -> tuple[float, float, float]:
    """``(a, thrust, torque)`` of the closed-form axial equilibrium (eq. 7): the Newton start.

    The induction ``a`` (0.3 where eq. 7 has no root), the thrust [N] and the generator torque
    [N*m]: ``torque`` if given, else the one that takes the closed-form power at ``omega``.
    """
    ax = plant.axial_equilibrium(pitch, lam, prm, V)
    a = float(ax["a"]) if np.isfinite(ax["a"]) else 0.3
    cp = float(ax["cp"]) if np.isfinite(ax["cp"]) else 0.3
    ct = float(ax["ct"]) if np.isfinite(ax["ct"]) else 0.7
    n_gb = float(plant.spec.drivetrain.gearbox_ratio)
    tq = torque if torque is not None else max(cp, 0.0) * 0.5 * rho * plant.area * V**3 / max(omega, 1e-3) / n_gb
    return a, ct * 0.5 * rho * plant.area * V**2, tq


def _pitch_guess(plant: "Plant", prm: Any, lam: float, V: float, rho: float, torque: float | None,
                 n_grid: int = 400) -> float:
    """Pitch on the feather side where the closed-form power matches the demanded torque.

    Searched on ``n_grid`` pitches from fine pitch to the actuator's maximum; fine pitch
    without a torque.
    """
    spec = plant.spec
    lim = spec.limits
    if torque is None:
        return lim.fine_pitch
    n_gb = float(spec.drivetrain.gearbox_ratio)
    om = lam * V / plant.radius
    p_req = torque * n_gb * om
    grid = np.linspace(lim.fine_pitch, spec.pitch_actuator.max_angle, n_grid)
    cp = plant.axial_equilibrium(grid, lam, prm, V)["cp"]
    pw = cp * 0.5 * rho * plant.area * V**3
    ok = np.isfinite(pw)
    if not ok.any():
        return lim.fine_pitch
    i0 = int(np.nanargmax(np.where(ok, pw, -np.inf)))
    for i in range(i0, len(grid)):
        if ok[i] and pw[i] <= p_req:
            return float(grid[i])
    return float(grid[-1])
