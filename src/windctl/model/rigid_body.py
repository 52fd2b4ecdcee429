"""Rigid-rotor dynamics ``M(phi) xi' + C(phi, xi) xi = tau`` (Pedersen & Fossen 2012, section 2.3).

Each blade is a line mass along its pitch axis with mass per length ``rho(r)``; only three
integrals enter: ``m = int rho dr``, ``m c_g = int rho r dr`` and ``m r_g^2 = int rho r^2 dr``.
The sums over blades are done exactly, so ``M`` is time-varying for N <= 2 and for N = 1 the
rotor is unbalanced.

With ``J_i = R_r [I, -S(p_i)]``, ``p_i = r R_b,i e_z`` (rotor-frame coordinates), the frame
angular velocity ``omega_f`` (``dR_r/dt = R_r S(omega_f)``) and the blade spin rate relative
to the frame ``phi' = Omega - omega_f,x``:

    M = sum_i int rho J_i^T J_i dr,      C = sum_i int rho J_i^T J_i' dr,

which gives ``M' = C + C^T`` and hence ``xi^T (M' - 2C) xi = 0`` (the rotor is conservative).
For a frame that does not roll (``omega_f,x = 0``) this is the paper's ``C`` with
``omega_a = omega - Omega e_x``.

Gravity enters through ``tau_g = sum_i int J_i^T (rho g_I) dr``; it vanishes in the angular
rows for a balanced rotor (N >= 2), as the paper notes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca

from .kinematics import _zeros, blade_axis, blade_azimuths, skew

__all__ = ["BladeInertia", "mass_matrix", "coriolis_matrix", "gravity_force", "paper_mass_matrix"]

Sym = Any


@dataclass(frozen=True)
class BladeInertia:
    """Line-mass properties of one blade about the rotor centre.

    Attributes
    ----------
    m : float
        Blade mass [kg].
    cg : float
        ``(1/m) int rho r dr`` [m].
    rg : float
        ``sqrt((1/m) int rho r^2 dr)`` [m].
    """

    m: float
    cg: float
    rg: float


def mass_matrix(phi: Sym, n_blades: int, blade: BladeInertia) -> Sym:
    """``M(phi) = sum_i int rho J_i^T J_i dr`` (6x6), blades only."""
    I3 = ca.DM.eye(3)
    M = _zeros(phi, 6, 6)
    for ang in blade_azimuths(phi, n_blades):
        S = skew(blade_axis(ang))
        blk = ca.vertcat(
            ca.horzcat(blade.m * I3, -blade.m * blade.cg * S),
            ca.horzcat(blade.m * blade.cg * S, -blade.m * blade.rg**2 * ca.mtimes(S, S)),
        )
        M = M + blk
    return M


def coriolis_matrix(phi: Sym, xi: Sym, frame_rate: Sym, n_blades: int, blade: BladeInertia) -> Sym:
    """``C(phi, xi) = sum_i int rho J_i^T J_i' dr`` (6x6), blades only.

    Parameters
    ----------
    phi : symbol
        Azimuth [rad].
    xi : (6,) symbol
        Quasi-velocities; ``xi[3]`` is the total blade angular rate about ``x_r``.
    frame_rate : (3,) symbol
        Angular velocity of the (non-spinning) rotor frame, in the rotor frame [rad/s].
    """
    wf = frame_rate
    phidot = xi[3] - wf[0]
    Sw = skew(wf)
    ex = ca.DM([1, 0, 0])
    m, mc, mr2 = blade.m, blade.m * blade.cg, blade.m * blade.rg**2
    Cm = _zeros(phi, 6, 6)
    for ang in blade_azimuths(phi, n_blades):
        e = blade_axis(ang)
        S = skew(e)
        Sdot = skew(phidot * ca.mtimes(skew(ex), e))  # S(p')/r with p' = phi' e_x x p
        top = ca.horzcat(m * Sw, mc * (-ca.mtimes(Sw, S) - Sdot))
        bot = ca.horzcat(mc * ca.mtimes(S, Sw), mr2 * (-ca.mtimes(ca.mtimes(S, Sw), S) - ca.mtimes(S, Sdot)))
        Cm = Cm + ca.vertcat(top, bot)
    return Cm


def gravity_force(phi: Sym, g_rotor: Sym, n_blades: int, blade: BladeInertia) -> Sym:
    """Generalized gravity force on the blades, ``sum_i [m g ; m c_g e_i x g]`` (6,).

    ``g_rotor`` is the gravity acceleration vector in the rotor frame [m/s^2].
    """
    tau = _zeros(phi, 6, 1)
    for ang in blade_azimuths(phi, n_blades):
        e = blade_axis(ang)
        tau = tau + ca.vertcat(blade.m * g_rotor, blade.m * blade.cg * ca.mtimes(skew(e), g_rotor))
    return tau


def paper_mass_matrix(phi: Sym, n_blades: int, blade: BladeInertia) -> Sym:
    """The paper's closed form ``M = N m [[I, -c_g C_N], [c_g C_N, r_g^2 D_N]]``.

    ``C_N = (1/N) sum_i S(R_b,i e_z)`` (zero for N >= 2) and
    ``D_N = -(1/N) sum_i S(R_b,i e_z)^2`` (``diag(1, 1/2, 1/2)`` for N >= 3; for N = 1, 2
    ``[[1,0,0],[0,c^2,cs],[0,cs,s^2]]``).
    """
    c, s = ca.cos(phi), ca.sin(phi)
    if n_blades == 1:
        CN = ca.vertcat(ca.horzcat(0, -c, -s), ca.horzcat(c, 0, 0), ca.horzcat(s, 0, 0))
    else:
        CN = ca.DM.zeros(3, 3)
    if n_blades < 3:
        DN = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c * c, c * s), ca.horzcat(0, c * s, s * s))
    else:
        DN = ca.diag(ca.DM([1, 0.5, 0.5]))
    Nm = n_blades * blade.m
    return Nm * ca.vertcat(ca.horzcat(ca.DM.eye(3), -blade.cg * CN), ca.horzcat(blade.cg * CN, blade.rg**2 * DN))
