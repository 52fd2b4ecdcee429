"""Settings of the nonlinear MPC (typed, frozen, validated in one pass).

All physical values are SI (s, rad, rad/s, N*m, W). Tolerances of the cost functions are the
Bryson-style "acceptable deviations": a residual ``(value - reference) / tolerance`` of 1 costs
as much as any other residual of 1. Tolerances that scale with the turbine are given as
fractions of its rated values (unit ``-``) and say so.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, is_dataclass
from typing import TYPE_CHECKING, Any, Literal, Mapping

from windctl.errors import InputError

if TYPE_CHECKING:
    from windctl.controllers.estimator import EKFSettings

__all__ = ["Objective", "WindSource", "SolverName", "HessianMode", "TrackingWeights", "EconomicWeights",
           "RTISettings", "IpoptSettings", "NMPCSettings"]

#: Cost of the OCP.
Objective = Literal["tracking", "economic"]
#: Where the predicted wind comes from: a perfect preview (LIDAR-like) or the EKF estimate.
WindSource = Literal["preview", "estimated"]
#: The OCP solver: SQP real-time iterations with OSQP, the full NLP with IPOPT, or the same
#: NLP set up in do-mpc (an outside peer, optional dependency; benchmarks only).
SolverName = Literal["rti-osqp", "ipopt", "do-mpc"]
#: Hessian of the RTI's QP: Gauss-Newton (least-squares costs only) or the exact Lagrangian
#: Hessian made positive definite block by block (eigenvalues clipped).
HessianMode = Literal["auto", "gauss-newton", "exact"]

_OBJECTIVES = ("tracking", "economic")
_WINDS = ("preview", "estimated")
_SOLVERS = ("rti-osqp", "ipopt", "do-mpc")
_HESSIANS = ("auto", "gauss-newton", "exact")


def _positive(owner: str, name: str, value: Any, *, allow_inf: bool = False, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{owner}.{name}", value, "a number") from None
    ok = (v > 0 or (allow_zero and v == 0)) and (math.isfinite(v) or (allow_inf and v == math.inf))
    if not ok or isinstance(value, bool):
        raise InputError(f"{owner}.{name}", value, "a finite value " + (">= 0" if allow_zero else "> 0")
                         + (" (or inf)" if allow_inf else ""))
    return v


def _coerce(cls: type, value: Any, owner: str) -> Any:
    """A nested settings object from an instance or a mapping of its fields."""
    if isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        names = {f.name for f in fields(cls)}
        bad = sorted(set(value) - names)
        if bad:
            raise InputError(f"{owner} setting", bad[0], f"one of {', '.join(sorted(names))}")
        return cls(**value)
    raise InputError(owner, value, f"a {cls.__name__} or a mapping of its fields")


@dataclass(frozen=True)
class TrackingWeights:
    """Tolerances of the tracking cost (stage cost ``1/2 dt sum(r_i^2)``, ``r_i = e_i / tol_i``).

    References come from the plant's own steady operating points at the stage's wind speed
    (baseline strategy: optimal tip-speed ratio and fine pitch below rated, i.e. the
    ``K omega^2`` law; rated speed and rated power above rated).

    Attributes
    ----------
    speed : float
        Rotor-speed tolerance, fraction of rated rotor speed [-].
    power : float
        Electrical-power tolerance, fraction of rated power [-].
    pitch : float
        Tolerance on the pitch's deviation from its steady value [rad] (weak regularization).
    torque : float
        Tolerance on the generator torque's deviation from its steady value, fraction of rated
        torque [-].
    thrust : float
        Tolerance on the thrust's deviation from its steady value, fraction of the largest
        steady thrust [-] (``inf`` = no load term).
    pitch_rate : float
        Pitch-rate tolerance [rad/s] (actuator use).
    torque_rate : float
        Generator-torque-rate tolerance, fraction of rated torque per second [1/s].
    terminal : float
        Weight of the terminal cost, in stage costs [-].
    """

    speed: float = 0.01
    power: float = 0.02
    pitch: float = 0.1
    torque: float = 0.2
    thrust: float = math.inf
    pitch_rate: float = 0.05
    torque_rate: float = 0.5
    terminal: float = 5.0

    def __post_init__(self) -> None:
        for f in fields(self):
            _positive("TrackingWeights", f.name, getattr(self, f.name), allow_inf=f.name != "terminal",
                      allow_zero=f.name == "terminal")


@dataclass(frozen=True)
class EconomicWeights:
    """Weights of the economic cost.

    Stage cost ``dt (-energy P_el / P_rated + 1/2 sum(r_i^2))`` with ``r`` the thrust deviation
    from its steady value (load), the actuator rates and a weak rotor-speed regularization;
    terminal cost ``-energy eta_gen J omega_N^2 / (2 P_rated)`` (the kinetic energy left in the
    rotor is worth what it would produce, so the horizon's end does not brake the rotor).

    Attributes
    ----------
    energy : float
        Weight of the produced energy [-] (per second of rated power).
    thrust : float
        Tolerance of the thrust deviation, fraction of the largest steady thrust [-].
    pitch_rate : float
        [rad/s]
    torque_rate : float
        Fraction of rated torque per second [1/s].
    speed : float
        Tolerance of the (weak) rotor-speed regularization towards the steady value, fraction
        of rated rotor speed [-] (``inf`` = none).
    """

    energy: float = 1.0
    thrust: float = 0.1
    pitch_rate: float = 0.05
    torque_rate: float = 0.5
    speed: float = 0.1

    def __post_init__(self) -> None:
        for f in fields(self):
            _positive("EconomicWeights", f.name, getattr(self, f.name), allow_inf=f.name != "energy")


@dataclass(frozen=True)
class RTISettings:
    """SQP real-time iteration with OSQP.

    Attributes
    ----------
    hessian : {"auto", "gauss-newton", "exact"}
        ``auto``: Gauss-Newton for the tracking cost, the regularized exact Lagrangian Hessian
        for the economic cost.
    regularization : float
        Added to the diagonal of the Gauss-Newton Hessian (scaled variables).
    exact_hessian_floor : float
        Smallest eigenvalue kept in each stage block of the exact Lagrangian Hessian (scaled
        variables). The default 1e-1 keeps the economic QPs well conditioned and does not move
        the SQP's fixed point. Measured with economic NMPC and preview in 200 s of NTM turbulence
        at 12 m/s: with 1e-2, 17 and 22 of 1000 QPs hit OSQP's iteration limit at seeds 0 and 1
        (with 1e-6, 17 at seed 0); with 1e-1, none at seeds 0-3, the same energy and blade DEL
        (909.7 MJ, 4.69 MN*m at seed 0) and a lower p99 solve time (11 ms against 41 ms at seed 0);
        against the converged NLP (30 samples) the relative cost gap stays at 1e-5 (median 8.1e-6,
        max 1.2e-5; with 1e-2: 7.6e-6, 1.6e-5) while the median QP time drops from 17 to 3 ms.
    eps_abs, eps_rel : float
        OSQP tolerances.
    max_iter : int
        OSQP iteration limit (a QP that hits it counts as a failure).
    time_limit : float
        OSQP time limit per QP [s] (0 = none); a QP that hits it counts as a failure.
    initial_iterations : int
        SQP iterations at the first sample (and after a re-initialization), from a rollout of
        the current state.
    polish : bool
        OSQP solution polishing.
    rho : float
        OSQP's ADMM step size.
    adaptive_rho : bool
        OSQP's adaptive step size.
    adaptive_rho_interval : int
        Iterations between rho adaptations. Large by default: each rho change costs a
        refactorization and most warm-started QPs converge well before it, while the rare
        hard QP (a gust front in the preview) still gets an adapted step size instead of
        running into ``max_iter`` (measured in 200 s of turbulence: interval 25 gives a median
        of 30 iterations; no adaptation a p99 of 815 and failures; 100 a p99 of about 100).
    """

    hessian: HessianMode = "auto"
    regularization: float = 1e-6
    exact_hessian_floor: float = 1e-1
    eps_abs: float = 1e-4
    eps_rel: float = 1e-4
    max_iter: int = 1000
    time_limit: float = 0.0
    initial_iterations: int = 5
    polish: bool = False
    rho: float = 0.1
    adaptive_rho: bool = True
    adaptive_rho_interval: int = 100

    def __post_init__(self) -> None:
        if self.hessian not in _HESSIANS:
            raise InputError("RTISettings.hessian", self.hessian, f"one of {', '.join(_HESSIANS)}")
        for n in ("regularization", "exact_hessian_floor", "eps_abs", "eps_rel", "rho"):
            _positive("RTISettings", n, getattr(self, n))
        _positive("RTISettings", "time_limit", self.time_limit, allow_zero=True)
        for n in ("max_iter", "initial_iterations", "adaptive_rho_interval"):
            v = getattr(self, n)
            lo = 0 if n == "initial_iterations" else 1
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise InputError(f"RTISettings.{n}", v, f"an integer >= {lo}")
        for n in ("polish", "adaptive_rho"):
            if not isinstance(getattr(self, n), bool):
                raise InputError(f"RTISettings.{n}", getattr(self, n), "True or False")


@dataclass(frozen=True)
class IpoptSettings:
    """The full NLP with IPOPT through CasADi ``nlpsol`` (exact Hessian, warm-started).

    Attributes
    ----------
    max_iter : int
        IPOPT iteration limit (0 forces a failure: useful to test the fallback).
    tol : float
        IPOPT convergence tolerance.
    max_wall_time : float
        IPOPT wall-time limit per solve [s] (0 = none).
    warm_start : bool
        Start from the previous solution shifted, with its multipliers.
    accept_acceptable : bool
        Count IPOPT's "solved to acceptable level" as a success.
    """

    max_iter: int = 200
    tol: float = 1e-6
    max_wall_time: float = 0.0
    warm_start: bool = True
    accept_acceptable: bool = True

    def __post_init__(self) -> None:
        if isinstance(self.max_iter, bool) or not isinstance(self.max_iter, int) or self.max_iter < 0:
            raise InputError("IpoptSettings.max_iter", self.max_iter, "an integer >= 0")
        _positive("IpoptSettings", "tol", self.tol)
        _positive("IpoptSettings", "max_wall_time", self.max_wall_time, allow_zero=True)
        for n in ("warm_start", "accept_acceptable"):
            if not isinstance(getattr(self, n), bool):
                raise InputError(f"IpoptSettings.{n}", getattr(self, n), "True or False")


@dataclass(frozen=True)
class NMPCSettings:
    """Settings of :class:`~windctl.controllers.nmpc.controller.NMPCController`.

    Attributes
    ----------
    solver : {"rti-osqp", "ipopt", "do-mpc"}
        ``do-mpc`` sets the same OCP up in do-mpc (a peer for benchmarks; ``ipopt`` settings apply).
    objective : {"tracking", "economic"}
    wind : {"preview", "estimated"}
        ``preview``: the perfect (LIDAR-like) preview of the rotor-effective wind from
        ``Measurements.wind_preview`` (information ``"preview-wind"``); ``estimated``: the
        EKF's wind estimate held over the horizon (information ``"estimated-wind"``).
    horizon : float
        Prediction horizon [s].
    intervals : int
        Shooting intervals; the sample period is ``horizon / intervals``.
    substeps : int
        RK4 steps per interval.
    azimuth_samples : int
        Azimuths over which the (periodic) plant is averaged in the prediction model
        (1 = evaluated at azimuth 0: the rotor's ``N``-per-rev terms are tiny for collective
        pitch; 2 removes the first ``N``-per-rev harmonic exactly).
    speed_limit : float
        Rotor-speed limit, multiple of rated [-] (soft constraint).
    power_limit : float
        Electrical-power limit, multiple of rated [-] (soft constraint).
    slack_l1, slack_l2 : float
        Penalties of the soft constraints' slacks (per second, slacks in fractions of the
        limit): ``dt (slack_l1 s + slack_l2 s^2 / 2)``.
    tracking, economic : TrackingWeights, EconomicWeights
    rti : RTISettings
    ipopt : IpoptSettings
    estimator : EKFSettings
    fallback_plan_steps : int
        After a failed solve, apply the last good plan, shifted, for at most this many
        samples; then the baseline controller until the solver recovers.
    compile : bool or None
        Compile the sensitivity functions with the C compiler (None = when one exists).
    """

    solver: SolverName = "rti-osqp"
    objective: Objective = "tracking"
    wind: WindSource = "estimated"
    horizon: float = 10.0
    intervals: int = 50
    substeps: int = 2
    azimuth_samples: int = 1
    speed_limit: float = 1.1
    power_limit: float = 1.0
    slack_l1: float = 100.0
    slack_l2: float = 1.0e4
    tracking: TrackingWeights = field(default_factory=TrackingWeights)
    economic: EconomicWeights = field(default_factory=EconomicWeights)
    rti: RTISettings = field(default_factory=RTISettings)
    ipopt: IpoptSettings = field(default_factory=IpoptSettings)
    estimator: "EKFSettings | None" = None
    fallback_plan_steps: int = 10
    compile: bool | None = None

    def __post_init__(self) -> None:
        from windctl.controllers.estimator import EKFSettings

        for name, val, allowed in (("solver", self.solver, _SOLVERS), ("objective", self.objective, _OBJECTIVES),
                                   ("wind", self.wind, _WINDS)):
            if val not in allowed:
                raise InputError(f"NMPCSettings.{name}", val, f"one of {', '.join(allowed)}")
        _positive("NMPCSettings", "horizon", self.horizon)
        for n, lo in (("intervals", 1), ("substeps", 1), ("azimuth_samples", 1), ("fallback_plan_steps", 0)):
            v = getattr(self, n)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise InputError(f"NMPCSettings.{n}", v, f"an integer >= {lo}")
        if not (1.0 < float(self.speed_limit) <= 2.0):
            raise InputError("NMPCSettings.speed_limit", self.speed_limit, "a multiple of rated speed in (1, 2]")
        if not (0.5 <= float(self.power_limit) <= 2.0):
            raise InputError("NMPCSettings.power_limit", self.power_limit, "a multiple of rated power in [0.5, 2]")
        _positive("NMPCSettings", "slack_l1", self.slack_l1, allow_zero=True)
        _positive("NMPCSettings", "slack_l2", self.slack_l2)
        object.__setattr__(self, "tracking", _coerce(TrackingWeights, self.tracking, "NMPCSettings.tracking"))
        object.__setattr__(self, "economic", _coerce(EconomicWeights, self.economic, "NMPCSettings.economic"))
        object.__setattr__(self, "rti", _coerce(RTISettings, self.rti, "NMPCSettings.rti"))
        object.__setattr__(self, "ipopt", _coerce(IpoptSettings, self.ipopt, "NMPCSettings.ipopt"))
        est = EKFSettings() if self.estimator is None else _coerce(EKFSettings, self.estimator, "NMPCSettings.estimator")
        object.__setattr__(self, "estimator", est)
        if self.compile is not None and not isinstance(self.compile, bool):
            raise InputError("NMPCSettings.compile", self.compile, "True, False or None")
        dt = self.dt
        if not (0.01 <= dt <= 2.0):
            raise InputError("NMPCSettings.horizon/intervals", (self.horizon, self.intervals),
                             f"a sample period horizon/intervals in [0.01, 2] s (got {dt:.4g} s)")

    @property
    def dt(self) -> float:
        """Sample period = interval length [s]."""
        return float(self.horizon) / int(self.intervals)

    @property
    def information(self) -> str:
        """``"preview-wind"`` or ``"estimated-wind"``."""
        return "preview-wind" if self.wind == "preview" else "estimated-wind"

    @property
    def hessian(self) -> str:
        """The Hessian the RTI uses (``auto`` resolved)."""
        if self.rti.hessian != "auto":
            return self.rti.hessian
        return "gauss-newton" if self.objective == "tracking" else "exact"

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly settings."""
        out = asdict(self)
        if is_dataclass(self.estimator):
            out["estimator"] = asdict(self.estimator)
        out["dt"] = self.dt
        return out
