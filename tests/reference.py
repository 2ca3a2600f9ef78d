"""A slow, plainly written reference for the model core (tests only).

The mode equations are not the core's closed forms: every acceleration comes from solving the
Newton-Euler equations of the block (translation, rotation about the CM, the contact
constraint and the friction law) as a linear system with numpy. Integration is scipy's
``solve_ivp`` (DOP853, tight tolerances) with terminal events. Closed forms of free rocking
(the time to the first impact, the energy) are here too.
"""

import math

import numpy as np
from scipy.integrate import quad, solve_ivp


def newton_euler(mode, sigma, nu, theta, omega, a_h, g_eff, block, phi_dd=0.0):
    """Solve for (x_ddot, y_ddot, theta_ddot, f_x, f_y) per unit mass in ROCK or ROCK_SLIDE.

    Unknowns z = [x'', y'', th'', fx, fy]. Equations: x'' + a_h = fx; y'' + g' = fy;
    (R^2/3) (th'' + phi_dd) = (r x f) with r = (-sigma R s, -R c) and phi_dd the deck's
    angular acceleration (th'' is relative to the deck). In ROCK the Euler force field
    -phi_dd x (x - pivot) also has a resultant, phi_dd (R c, -sigma R s) per unit mass, added
    to the translation equations; in ROCK_SLIDE it is taken about the CM (spec §9). The
    corner stays on the deck
    (y'' = R(sigma s th'' - c w^2)); and either the corner is stuck (u'' = 0) or slips with
    kinetic friction (fx = -nu mu_k fy).
    """
    R = block.R
    q = block.psi - sigma * theta
    s, co = math.sin(q), math.cos(q)
    A = np.zeros((5, 5))
    rhs = np.zeros(5)
    A[0, 0], A[0, 3], rhs[0] = 1.0, -1.0, -a_h
    A[1, 1], A[1, 4], rhs[1] = 1.0, -1.0, -g_eff
    A[2, 2], A[2, 3], A[2, 4] = R * R / 3.0, -R * co, sigma * R * s
    rhs[2] = -R * R / 3.0 * phi_dd
    if mode == 'rock':
        rhs[0] += R * co * phi_dd
        rhs[1] -= sigma * R * s * phi_dd
    A[3, 1], A[3, 2], rhs[3] = 1.0, -R * sigma * s, -R * co * omega ** 2
    if mode == 'rock':
        # u'' = x'' + R (c th'' + sigma s w^2) = 0
        A[4, 0], A[4, 2], rhs[4] = 1.0, R * co, -R * sigma * s * omega ** 2
    else:
        A[4, 3], A[4, 4] = 1.0, nu * block.mu_k
    return np.linalg.solve(A, rhs)


def rock_reference(block, excitation, t_end, theta0, restitution_ratio=None, rtol=1e-12,
                   atol=1e-14):
    """Pure rocking with impacts (no sliding), Housner impacts from the W-matrix impulse."""
    t, theta, omega = 0.0, theta0, 0.0
    sigma = 1.0 if theta0 > 0 else -1.0
    impacts = []
    ts, ths = [t], [theta]
    while t < t_end:
        def f(tt, y, sigma=sigma):
            a_h, a_v = excitation(tt)
            z = newton_euler('rock', sigma, 0.0, y[0], y[1], float(a_h), block.g + float(a_v),
                             block)
            return [y[1], z[2]]

        def hit(tt, y, sigma=sigma):
            return sigma * y[0]
        hit.terminal, hit.direction = True, -1
        sol = solve_ivp(f, (t, t_end), [theta, omega], method='DOP853', rtol=rtol,
                        atol=atol, events=hit)
        ts.append(sol.t[-1])
        ths.append(sol.y[0, -1])
        if sol.status != 1:
            break
        t = sol.t_events[0][0]
        omega1 = sol.y_events[0][0][1]
        r = np.array([sigma * block.b, -block.h])  # new corner O' relative to the CM
        J = np.array([[1.0, 0.0, -r[1]], [0.0, 1.0, r[0]]])
        W = J @ np.diag([1.0, 1.0, 3.0 / block.R ** 2]) @ J.T
        v_cm = np.array([-block.h * omega1, sigma * block.b * omega1, omega1])
        P = -np.linalg.solve(W, J @ v_cm)
        omega2 = omega1 + 3.0 / block.R ** 2 * (r[0] * P[1] - r[1] * P[0])
        if restitution_ratio is not None:
            omega2 = restitution_ratio * omega1
        impacts.append((t, omega1, omega2))
        theta, omega, sigma = 0.0, omega2, -sigma
    return np.array(impacts), (ts[-1], ths[-1])


def slide_reference(block, excitation, t_start, v0, t_end):
    """SLIDE from velocity v0 until the slip stops (or t_end): returns (t_stop, u, v)."""
    nu = math.copysign(1.0, v0)

    def f(tt, y):
        a_h, a_v = excitation(tt)
        return [y[1], -float(a_h) - nu * block.mu_k * (block.g + float(a_v))]

    def stop(tt, y):
        return nu * y[1]
    stop.terminal, stop.direction = True, -1
    sol = solve_ivp(f, (t_start, t_end), [0.0, v0], method='DOP853', rtol=1e-12, atol=1e-14,
                    events=stop)
    return sol.t[-1], sol.y[0, -1], sol.y[1, -1]


def rock_slide_reference(block, excitation, sigma, nu, theta0, omega0, v0, t_end):
    """ROCK_SLIDE until the slip stops, theta returns to 0 or t_end: (t, theta, omega, u, v)."""
    def f(tt, y):
        a_h, a_v = excitation(tt)
        z = newton_euler('slide', sigma, nu, y[0], y[1], float(a_h), block.g + float(a_v),
                         block)
        q = block.psi - sigma * y[0]
        u_ddot = z[0] + block.R * (math.cos(q) * z[2] + sigma * math.sin(q) * y[1] ** 2)
        return [y[1], z[2], y[3], u_ddot]

    def stop(tt, y):
        return nu * y[3]

    def hit(tt, y):
        return sigma * y[0]
    stop.terminal = hit.terminal = True
    stop.direction = hit.direction = -1
    sol = solve_ivp(f, (0.0, t_end), [theta0, omega0, 0.0, v0], method='DOP853', rtol=1e-12,
                    atol=1e-14, events=[stop, hit])
    return (sol.t[-1], *sol.y[:, -1])


def exact_time_to_impact(block, theta0):
    """Free rocking from rest at ``theta0`` [rad]: the time [s] to the first impact, by
    quadrature of the energy integral ``t = int_0^theta0 dtheta / (p sqrt(2 (cos(psi - theta0)
    - cos(psi - theta))))``."""
    psi, p = block.psi, block.p

    def f(theta):  # integrand times sqrt(theta0 - theta), smooth on [0, theta0]
        d = theta0 - theta
        half = 1.0 if d == 0.0 else math.sin(0.5 * d) / (0.5 * d)
        return 1.0 / math.sqrt(math.sin(psi - 0.5 * (theta0 + theta)) * half)
    value, _ = quad(f, 0.0, theta0, weight='alg', wvar=(0.0, -0.5), epsabs=1e-15, epsrel=1e-13)
    return value / (p * math.sqrt(2.0))


def rocking_energy(block, theta, theta_dot):
    """Energy per unit mass of rocking about a corner [J/kg], zero at rest:
    ``(2/3) R^2 theta_dot^2 + g R (cos(psi - |theta|) - cos psi)`` (arrays welcome)."""
    R, g, psi = block.R, block.g, block.psi
    return (2.0 / 3.0) * R ** 2 * theta_dot ** 2 + g * R * (
        np.cos(psi - np.abs(theta)) - math.cos(psi))
