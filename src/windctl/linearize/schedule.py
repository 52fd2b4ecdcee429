"""Operating points over a wind-speed schedule.

:func:`trim_schedule` finds the steady (azimuth-averaged) operating points of a plant under
the baseline operating strategy of :meth:`windctl.model.plant.Plant.trim`:

* below rated: rotor speed ``clip(lambda* V / R, min, rated)`` at the model's CP-optimal
  tip-speed ratio ``lambda*`` and fine pitch; the generator torque is solved for;
* above rated (where the below-rated point would exceed rated power): rated rotor speed and
  rated power (constant torque ``P / (eta n Omega_rated)``); the collective pitch is solved
  for, on the feather side.

The equations are those of :mod:`windctl.model.trim` (the averaged state derivative of the
inflow, rotor, generator and tower equations is zero; actuator states equal their commands,
structural velocities are zero), solved here by Newton's method with CasADi Jacobians,
each point warm-started from its converged neighbour (continuation in wind speed). A point
that fails is retried from the closed-form guess, then by continuation in smaller wind steps
from the last converged point, then by the plant's own trim. A point that cannot be trimmed
at all is *listed* in the result with the reason; the schedule never raises for it.
"""

from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterator, Literal, Sequence

import casadi as ca
import numpy as np

from ..model.newton import damped_newton
from ..model.plant import plant_cache
from ..errors import InputError, SolverError, WindctlError, check_finite

if TYPE_CHECKING:
    from ..model.params import RotorParams
    from ..model.plant import OperatingPoint, Plant

__all__ = ["TrimFailure", "TrimSchedule", "trim_schedule", "parse_wind_range"]

Free = Literal["generator_torque", "pitch"]

#: Trim range of wind speeds [m/s] (as in :meth:`Plant.trim`).
TRIM_WIND_RANGE = (0.5, 60.0)


@dataclass(frozen=True)
class TrimFailure:
    """A wind speed of the schedule that could not be trimmed.

    Attributes
    ----------
    wind_speed : float
        [m/s]
    reason : str
        Why (the last solver message or the check that failed).
    """

    wind_speed: float
    reason: str


@dataclass(frozen=True)
class TrimSchedule:
    """Operating points over a wind-speed schedule.

    Attributes
    ----------
    requested : tuple of float
        The wind speeds asked for [m/s], in the order given.
    points : tuple of OperatingPoint
        The trimmed points, in increasing wind speed.
    failures : tuple of TrimFailure
        The wind speeds that could not be trimmed, with the reason.
    retried : tuple of float
        Wind speeds that needed a fallback (not the warm start) to converge.
    """

    requested: tuple[float, ...]
    points: tuple["OperatingPoint", ...]
    failures: tuple[TrimFailure, ...] = ()
    retried: tuple[float, ...] = ()

    @property
    def ok(self) -> bool:
        """True if every requested point was trimmed."""
        return not self.failures

    @property
    def wind_speeds(self) -> np.ndarray:
        """Wind speeds of the trimmed points [m/s]."""
        return np.array([op.wind_speed for op in self.points])

    def __len__(self) -> int:
        return len(self.points)

    def __iter__(self) -> Iterator["OperatingPoint"]:
        return iter(self.points)

    def __getitem__(self, i: int) -> "OperatingPoint":
        return self.points[i]

    def point(self, wind_speed: float) -> "OperatingPoint":
        """The trimmed point at ``wind_speed`` (within 1e-9 m/s)."""
        for op in self.points:
            if abs(op.wind_speed - wind_speed) < 1e-9:
                return op
        failed = [f for f in self.failures if abs(f.wind_speed - wind_speed) < 1e-9]
        why = f" (failed: {failed[0].reason})" if failed else ""
        raise InputError("wind_speed", wind_speed, f"a trimmed wind speed of the schedule{why}")

    def series(self, plant: "Plant", name: str) -> np.ndarray:
        """Values of a state, input or output ``name`` over the trimmed points."""
        for ss, attr in ((plant.states, "x"), (plant.inputs, "u"), (plant.outputs, "y"), (plant.disturbances, "d")):
            if name in ss:
                i = ss.index(name)
                return np.array([getattr(op, attr)[i] for op in self.points])
        raise InputError("name", name, "a state, input, output or disturbance of the plant")

    def table(self, plant: "Plant") -> str:
        """A Markdown table of the points (speed in rpm, pitch in deg, power in kW) and failures."""
        rows = ["| wind [m/s] | region | rotor speed [rpm] | pitch [deg] | gen. torque [kN*m] | power [kW] "
                "| residual |", "|---|---|---|---|---|---|---|"]
        for op in self.points:
            y = plant.outputs.as_dict(op.y)
            rows.append(f"| {op.wind_speed:.2f} | {op.region} | {y['rotor_speed'] * 30 / math.pi:.3f} "
                        f"| {math.degrees(y['pitch_collective']):.3f} | {y['generator_torque'] / 1e3:.3f} "
                        f"| {y['electrical_power'] / 1e3:.1f} | {op.residual:.1e} |")
        for f in self.failures:
            rows.append(f"| {f.wind_speed:.2f} | FAILED | | | | | {f.reason} |")
        return "\n".join(rows)


def parse_wind_range(text: str, field: str = "--wind") -> tuple[float, ...]:
    """Parse ``A:B:STEP`` (B included), ``A:B`` (step 1), a comma list or one value [m/s].

    Raises
    ------
    InputError
        Naming ``field`` for text that is not such a schedule.
    """
    expected = "A:B:STEP with A <= B and STEP > 0 (m/s, B included), a comma list or one wind speed"
    s = str(text).strip()
    num = r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?"
    try:
        if ":" in s:
            parts = s.split(":")
            if len(parts) not in (2, 3) or not all(re.fullmatch(num, p.strip()) for p in parts):
                raise ValueError
            a, b = float(parts[0]), float(parts[1])
            step = float(parts[2]) if len(parts) == 3 else 1.0
            if not (step > 0 and b >= a):
                raise ValueError
            n = int(math.floor((b - a) / step + 1e-9))
            if n > 100000:
                raise ValueError
            vals = [round(a + k * step, 10) for k in range(n + 1)]
        else:
            parts = [p.strip() for p in s.split(",")]
            if not parts or not all(re.fullmatch(num, p) for p in parts):
                raise ValueError
            vals = [float(p) for p in parts]
    except ValueError:
        raise InputError(field, text, expected) from None
    return tuple(vals)


# ----------------------------------------------------------------------------------------
# the trim problem (cached per plant)
# ----------------------------------------------------------------------------------------
@dataclass
class _Problem:
    free: str
    unknown_names: list[str]
    resjac: ca.Function  # (z, q, d, p) -> (r, J)
    res: ca.Function  # (z, q, d, p) -> r
    assemble: ca.Function  # (z, q) -> (x, u)
    eq_index: list[int]
    rotor_row: int
    scale: np.ndarray


def _problem(plant: "Plant", free: Free, n_samples: int) -> _Problem:
    cache = plant_cache(plant)
    key = ("schedule-trim", free, n_samples)
    if key in cache:
        return cache[key]
    from ..model.trim import averaged_functions

    F, _ = averaged_functions(plant, n_samples)
    st, ins = plant.states, plant.inputs
    unknown = [n for n in st.names if n.startswith("inflow_")
               or n in ("shaft_twist", "tower_fa_displacement", "tower_ss_displacement")]
    eqs = [n for n in st.names if n.startswith("inflow_")
           or n in ("rotor_speed", "generator_speed", "tower_fa_velocity", "tower_ss_velocity")]
    nz = len(unknown) + 1
    if nz != len(eqs):  # pragma: no cover - guarded by the plant's state layout
        raise SolverError(f"trim problem is not square: unknowns {unknown} + {free}, equations {eqs}")
    z = ca.MX.sym("z", nz)
    q = ca.MX.sym("q", 3)  # rotor speed, collective pitch, generator torque
    D = ca.MX.sym("d", len(plant.disturbances))
    P = ca.MX.sym("p", len(plant.parameters))
    omega = q[0]
    pitch = z[nz - 1] if free == "pitch" else q[1]
    torque = z[nz - 1] if free == "generator_torque" else q[2]
    u: list[Any] = [0] * len(ins)
    for i, n in enumerate(ins.names):
        if n == "generator_torque_command":
            u[i] = torque
        elif n.startswith("pitch_command_cyclic"):
            u[i] = 0
        else:
            u[i] = pitch
    U = ca.vertcat(*u)
    n_gb = float(plant.spec.drivetrain.gearbox_ratio)
    x: list[Any] = [0] * len(st)
    for i, n in enumerate(st.names):
        if n in unknown:
            x[i] = z[unknown.index(n)]
        elif n == "rotor_speed":
            x[i] = omega
        elif n == "generator_speed":
            x[i] = n_gb * omega
        elif n == "generator_torque":
            x[i] = torque
        elif n.startswith("pitch_rate"):
            x[i] = 0
        elif n.startswith("pitch"):
            x[i] = U[ins.index(n.replace("pitch", "pitch_command", 1))]
        else:  # azimuth, structural velocities
            x[i] = 0
    X = ca.vertcat(*x)
    fx = F(X, U, D, P)
    R = plant.radius
    scale = {"inflow_mean": 1.0, "inflow_cos": R, "inflow_sin": R, "rotor_speed": R, "generator_speed": R / n_gb,
             "tower_fa_velocity": 1.0, "tower_ss_velocity": 1.0}
    eq_index = [st.index(n) for n in eqs]
    r = ca.vertcat(*[fx[i] * scale[n] for i, n in zip(eq_index, eqs)])
    resjac = ca.Function("sched_resjac", [z, q, D, P], [r, ca.jacobian(r, z)])
    res = ca.Function("sched_res", [z, q, D, P], [r])
    try:  # scalar (SX) evaluation is faster; not possible through the quasi-steady rootfinder
        resjac, res = resjac.expand(), res.expand()
    except RuntimeError:
        pass
    prob = _Problem(
        free=free,
        unknown_names=unknown + [free],
        resjac=resjac,
        res=res,
        assemble=ca.Function("sched_asm", [z, q], [X, U]),
        eq_index=eq_index,
        rotor_row=eqs.index("rotor_speed"),
        scale=np.array([scale[n] for n in eqs]),
    )
    cache[key] = prob
    return prob


@dataclass
class _Context:
    plant: Any
    d_of: Any
    p: np.ndarray
    prm: Any
    tsr: float
    n_samples: int
    tol: float
    max_iter: int
    rated_torque: float
    solves: int = 0


def _closed_form_guess(ctx: _Context, prob: _Problem, V: float, omega: float, pitch: float | None,
                       torque: float | None) -> np.ndarray:
    from ..model.trim import _closed_form_point, _pitch_guess

    plant = ctx.plant
    spec = plant.spec
    rho = float(ctx.p[0])
    lam = omega * plant.radius / V
    if pitch is None:
        pitch = _pitch_guess(plant, ctx.prm, lam, V, rho, torque if torque is not None else ctx.rated_torque,
                             n_grid=300)
    a, thrust, tq = _closed_form_point(plant, ctx.prm, pitch, lam, V, rho, omega, torque)
    n_gb = float(spec.drivetrain.gearbox_ratio)
    z = []
    for n in prob.unknown_names[:-1]:
        if n == "inflow_mean":
            z.append(a * V)
        elif n == "tower_fa_displacement":
            z.append(thrust / float(spec.tower.stiffness_fa))
        elif n == "shaft_twist":
            z.append(n_gb * tq / float(spec.drivetrain.torsional_stiffness))
        else:
            z.append(0.0)
    z.append(tq if prob.free == "generator_torque" else pitch)
    return np.array(z)


def _solve_point(ctx: _Context, free: Free, V: float, omega: float, pitch: float, torque: float,
                 z0: np.ndarray | None) -> tuple[Any, str]:
    """One Newton solve; returns ``(OperatingPoint or None, message)``."""
    from ..model.plant import OperatingPoint
    from ..model.trim import averaged_functions

    plant = ctx.plant
    prob = _problem(plant, free, ctx.n_samples)
    d = ctx.d_of(V)
    q = np.array([omega, pitch, torque])
    pa = plant.spec.pitch_actuator
    bounds = (pa.min_angle, pa.max_angle) if free == "pitch" else None
    if z0 is None:
        z0 = _closed_form_guess(ctx, prob, V, omega, None if free == "pitch" else pitch,
                                None if free == "generator_torque" else torque)
    args = (q, d, ctx.p)
    sol = damped_newton(lambda zz: prob.res(zz, *args), lambda zz: prob.resjac(zz, *args), z0, tol=ctx.tol,
                        max_iter=ctx.max_iter, last_bounds=bounds, max_halvings=25)
    z, J, msg = sol.z, sol.jacobian, sol.message
    ctx.solves += 1
    if msg:
        return None, f"{free} trim at {V:.4g} m/s: {msg}"
    if free == "pitch":
        if not (pa.min_angle - 1e-9 <= z[-1] <= pa.max_angle + 1e-9):
            return None, f"pitch {z[-1]:.4g} rad outside the actuator range [{pa.min_angle:.4g}, {pa.max_angle:.4g}]"
        if J[prob.rotor_row, -1] >= 0:
            return None, f"stall-side solution at pitch {math.degrees(z[-1]):.2f} deg (torque rises with pitch)"
    x, u = (np.asarray(v).ravel() for v in prob.assemble(z, q))
    _, H = averaged_functions(plant, ctx.n_samples)
    y = np.asarray(H(x, u, d, ctx.p)).ravel()
    r = np.asarray(prob.res(z, q, d, ctx.p)).ravel()
    resid = float(np.max(np.abs(r / prob.scale)))
    op = OperatingPoint(x=x, u=u, d=d, p=ctx.p, y=y, wind_speed=float(V), region="given", residual=resid)
    return op, ""


def _z_of(op: Any, plant: Any, prob: _Problem) -> np.ndarray:
    vals = []
    for n in prob.unknown_names[:-1]:
        vals.append(op.x[plant.states.index(n)])
    if prob.free == "pitch":
        vals.append(op.y[plant.outputs.index("pitch_collective")])
    else:
        vals.append(op.u[plant.inputs.index("generator_torque_command")])
    return np.array(vals, dtype=float)


def _predict(plant: Any, prob: _Problem, history: list[Any], V: float) -> np.ndarray | None:
    """Warm start at ``V`` from the converged neighbours: secant extrapolation of the last two."""
    if not history:
        return None
    z1 = _z_of(history[-1], plant, prob)
    V1 = history[-1].wind_speed
    if len(history) >= 2 and abs(V - V1) <= 2.5 * abs(V1 - history[-2].wind_speed) + 1e-12:
        z2 = _z_of(history[-2], plant, prob)
        V2 = history[-2].wind_speed
        if abs(V1 - V2) > 1e-12:
            return z1 + (z1 - z2) * (V - V1) / (V1 - V2)
    if "inflow_mean" in prob.unknown_names:
        z1 = z1.copy()
        z1[prob.unknown_names.index("inflow_mean")] *= V / V1
    return z1


def _trim_one(ctx: _Context, V: float, prev: dict[str, list[Any]]) -> tuple[Any, str, bool]:
    """Trim ``V`` under the baseline strategy; returns ``(op or None, reason, retried)``."""
    from dataclasses import replace

    plant = ctx.plant
    lim = plant.spec.limits
    retried = False
    reasons: list[str] = []

    def attempt(free: Free, omega: float, pitch: float, torque: float) -> Any:
        nonlocal retried
        prob = _problem(plant, free, ctx.n_samples)
        history = prev.get(free, [])
        z0 = _predict(plant, prob, history, V)
        if z0 is not None:
            op, msg = _solve_point(ctx, free, V, omega, pitch, torque, z0)
            if op is not None:
                return op
            reasons.append(msg)
            retried = True
        op, msg = _solve_point(ctx, free, V, omega, pitch, torque, None)
        if op is not None:
            return op
        reasons.append(msg)
        retried = True
        if free == "pitch":  # feather-side restarts
            for p0 in (0.1, 0.2, 0.35, 0.5, 0.7):
                z0 = _closed_form_guess(ctx, prob, V, omega, None, torque)
                z0[-1] = max(z0[-1], p0)
                op, msg = _solve_point(ctx, free, V, omega, pitch, torque, z0)
                if op is not None:
                    return op
            reasons.append(msg)
        if history:  # continuation in smaller wind steps from the last converged point
            warm = history[-1]
            for n_sub in (4, 16):
                last = warm
                ok = True
                for k in range(1, n_sub + 1):
                    Vk = warm.wind_speed + (V - warm.wind_speed) * k / n_sub
                    omk = omega if free == "pitch" else _omega_below(ctx, Vk)
                    opk, msg = _solve_point(ctx, free, Vk, omk, pitch, torque, _z_of(last, plant, prob))
                    if opk is None:
                        ok = False
                        break
                    last = opk
                if ok:
                    return last
            reasons.append(f"continuation from {warm.wind_speed:.4g} m/s failed: {msg}")
        return None

    def below() -> Any:
        op = attempt("generator_torque", _omega_below(ctx, V), lim.fine_pitch, 0.0)
        if op is None:
            return None, False
        p_el = float(op.y[plant.outputs.index("electrical_power")])
        return op, p_el <= lim.rated_power * (1 + 1e-9)

    def above() -> Any:
        return attempt("pitch", lim.rated_rotor_speed, lim.fine_pitch, ctx.rated_torque)

    pitch_row = plant.outputs.index("pitch_collective")
    last_above = prev.get("pitch", [])
    if last_above and last_above[-1].wind_speed < V:
        # above rated at a lower wind: above rated here too unless the pitch reaches fine pitch
        op = above()
        if op is not None and op.y[pitch_row] > lim.fine_pitch + 1e-9:
            return replace(op, region="above-rated"), "", retried
    op, is_below = below()
    if op is not None and is_below:
        return replace(op, region="below-rated"), "", retried
    if op is None and V < lim.rated_wind_speed * 0.9:
        return None, "; ".join(reasons), retried
    op = above()
    if op is not None:
        return replace(op, region="above-rated"), "", retried
    try:  # last resort: the plant's own trim
        op = plant.trim(V, params=ctx.prm, air_density=float(ctx.p[0]), azimuth_samples=ctx.n_samples)
        return op, "", True
    except WindctlError as exc:
        reasons.append(f"Plant.trim: {exc}")
    return None, "; ".join(reasons), True


def _omega_below(ctx: _Context, V: float) -> float:
    lim = ctx.plant.spec.limits
    return float(np.clip(ctx.tsr * V / ctx.plant.radius, lim.min_rotor_speed, lim.rated_rotor_speed))


def trim_schedule(plant: "Plant", winds: Sequence[float] | np.ndarray, *, params: "RotorParams | None" = None,
                  air_density: float | None = None, wind_direction: float = 0.0, shear_exponent: float = 0.0,
                  azimuth_samples: int = 8, tol: float = 1e-9, max_iter: int = 40,
                  progress: bool | None = None) -> TrimSchedule:
    """Trim the plant over a schedule of wind speeds (baseline operating strategy).

    Parameters
    ----------
    plant : Plant
        Any configuration (``fixed``, ``tower``, ``prescribed``) and pitch input.
    winds : sequence of float
        Wind speeds [m/s], any order; duplicates are trimmed once.
    params : RotorParams, optional
        Parameter set (default: the plant's).
    air_density : float, optional
        [kg/m^3] (default: the turbine's).
    wind_direction, shear_exponent : float
        Steady inflow of every point ([rad], [-]).
    azimuth_samples : int
        Azimuths of the averaged plant (8 removes harmonics 1..7 exactly).
    tol : float
        Newton tolerance on the scaled residual (tip-equivalent accelerations [m/s^2]).
    max_iter : int
        Newton iterations per attempt.
    progress : bool or None
        Show a tqdm progress bar on stderr (None: only when stderr is a terminal).

    Returns
    -------
    TrimSchedule
        Points in increasing wind speed; failures listed with the reason.

    Raises
    ------
    InputError
        For wind speeds that are not finite numbers, or bad options.
    """
    from ..model.trim import optimal_tsr

    vals = np.atleast_1d(np.asarray(winds, dtype=object))
    requested = tuple(check_finite("winds", w) for w in vals.ravel())
    if not requested:
        raise InputError("winds", winds, "at least one wind speed")
    if not (isinstance(azimuth_samples, int) and azimuth_samples >= 1):
        raise InputError("azimuth_samples", azimuth_samples, "an integer >= 1")
    if not (tol > 0):
        raise InputError("tol", tol, "a tolerance > 0")
    prm = params or plant.params
    p = plant.parameter_vector(prm, air_density=air_density)
    plant.disturbance_vector(10.0, wind_direction=wind_direction, shear_exponent=shear_exponent)  # validates both
    lim = plant.spec.limits
    ctx = _Context(plant=plant, d_of=lambda V: plant.disturbance_vector(V, wind_direction=wind_direction,
                                                                        shear_exponent=shear_exponent),
                   p=p, prm=prm, tsr=optimal_tsr(plant, prm)[0], n_samples=azimuth_samples, tol=tol, max_iter=max_iter,
                   rated_torque=lim.rated_power / (float(plant.spec.drivetrain.generator_efficiency)
                                                   * float(plant.spec.drivetrain.gearbox_ratio)
                                                   * lim.rated_rotor_speed))
    order = sorted(set(requested))
    points: list[Any] = []
    failures: list[TrimFailure] = []
    retried: list[float] = []
    prev: dict[str, list[Any]] = {}
    bar = _progress(len(order), "trim", progress)
    try:
        for V in order:
            if not (TRIM_WIND_RANGE[0] <= V <= TRIM_WIND_RANGE[1]):
                failures.append(TrimFailure(V, f"outside the trim range [{TRIM_WIND_RANGE[0]:g}, "
                                               f"{TRIM_WIND_RANGE[1]:g}] m/s"))
                bar.update(1)
                continue
            try:
                op, reason, was_retried = _trim_one(ctx, V, prev)
            except WindctlError as exc:  # an input check inside the model
                op, reason, was_retried = None, str(exc), True
            if op is None:
                failures.append(TrimFailure(V, reason or "no equilibrium found"))
            else:
                points.append(op)
                prev.setdefault("pitch" if op.region == "above-rated" else "generator_torque", []).append(op)
                if was_retried:
                    retried.append(V)
            bar.update(1)
    finally:
        bar.close()
    return TrimSchedule(requested=requested, points=tuple(points), failures=tuple(failures), retried=tuple(retried))


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass

    def set_postfix_str(self, s: str) -> None:
        pass


def _progress(total: int, desc: str, progress: bool | None) -> Any:
    """A tqdm bar on stderr, or a no-op bar."""
    show = (sys.stderr.isatty() if progress is None else bool(progress)) and total > 1
    if not show:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="pt", leave=False, file=sys.stderr)
