"""Closed-form / ready-to-code formulas of the free-fibre membrane limits (derivation.md).

Everything is per unit reference volume, divided by G.  Variables x = (l1, l2, phi); the
fibre shear gamma = d.t1 with d = F N3 = l3 n + gamma t1.

The *fibre term* of a magnet model is

    Wf(x; m, mu, bb, cc) = min_gamma [ 1/2 mu gamma^2 - B gamma + C + Wmag(x, gamma) ],
    B = l1 * bb,  C = l1^2 * cc,

with mu = mu_s = ga + sum_b g_b xi1^2 xi2^2 the shear stiffness at fixed internal state and
(bb, cc) = (sum_b g_b xi1 xi2^2 s_b, 1/2 sum_b g_b xi2^2 s_b^2) the dashpot-shear terms of
assumption (b) (bb = cc = 0: hyperelastic, or assumption (a)).  The total energy is
Wnormal(l1, l2; xi) (spring + branches with the normal-fibre e3) + Wf.
"""
import math


def _reduce(W, Wx, Wxx, Wxg, Wgg, g):
    """Envelope theorem + implicit function theorem: derivatives of min_gamma W."""
    H = [[Wxx[i][j] - Wxg[i] * Wxg[j] / Wgg for j in range(3)] for i in range(3)]
    dg = [-Wxg[i] / Wgg for i in range(3)]
    return dict(w=W, grad=list(Wx), hess=H, gamma=g, dgamma=dg, wgg=Wgg)


def zhao_fibre(l1, l2, phi, m, mu, bb=0.0, cc=0.0):
    """zhao2019, Wmag = -m (F N3).e_z = -m (l3 cos phi + gamma sin phi)."""
    l3 = 1.0 / (l1 * l2)
    sp, cp = math.sin(phi), math.cos(phi)
    B, C = l1 * bb, l1 * l1 * cc
    g = (m * sp + B) / mu                       # exact minimiser
    mc, ms = m * cp * l3, m * sp * l3
    W = 0.5 * mu * g * g - B * g + C - mc - m * g * sp
    Wx = [mc / l1 - g * bb + 2.0 * l1 * cc, mc / l2, ms - m * g * cp]
    Wxx = [[-2.0 * mc / l1**2 + 2.0 * cc, -mc / (l1 * l2), -ms / l1],
           [-mc / (l1 * l2), -2.0 * mc / l2**2, -ms / l2],
           [-ms / l1, -ms / l2, mc + m * g * sp]]
    Wxg = [-bb, 0.0, -m * cp]
    return _reduce(W, Wx, Wxx, Wxg, mu, g)


def yan_parts(l1, l2, phi, g, m, mu, bb=0.0, cc=0.0):
    """yan2023, Wmag = -m (R N3).e_z = -m cos(phi - psi), psi = atan(gamma/S), S = l1 + l3:
    value and all partials in (l1, l2, phi, gamma) at a given gamma."""
    l3 = 1.0 / (l1 * l2)
    S = l1 + l3
    S1, S2 = 1.0 - l3 / l1, -l3 / l2
    S11, S12, S22 = 2.0 * l3 / l1**2, l3 / (l1 * l2), 2.0 * l3 / l2**2
    sp, cp = math.sin(phi), math.cos(phi)
    B, C = l1 * bb, l1 * l1 * cc
    D = S * S + g * g
    rho = math.sqrt(D)
    ca = (S * cp + g * sp) / rho               # cos(phi - psi) = (R N3).e_z
    sa = (S * sp - g * cp) / rho               # sin(phi - psi)
    # psi = atan(g/S) and its partials
    pS, pg = -g / D, S / D
    pSS, pgg, pSg = 2.0 * S * g / D**2, -2.0 * S * g / D**2, (g * g - S * S) / D**2
    # Wmag = -m cos(phi - psi): d/dpsi = -m sa, d2/dpsi2 = m ca, d/dphi = m sa,
    # d2/dphi2 = m ca, d2/dphi dpsi = -m ca
    WS = -m * sa * pS
    WSS = m * ca * pS * pS - m * sa * pSS
    WSg = m * ca * pS * pg - m * sa * pSg
    W = 0.5 * mu * g * g - B * g + C - m * ca
    Wg = mu * g - B - m * sa * pg
    Wgg = mu + m * ca * pg * pg - m * sa * pgg
    Wx = [WS * S1 - g * bb + 2.0 * l1 * cc, WS * S2, m * sa]
    Wxx = [[WSS * S1 * S1 + WS * S11 + 2.0 * cc, WSS * S1 * S2 + WS * S12, -m * ca * pS * S1],
           [WSS * S1 * S2 + WS * S12, WSS * S2 * S2 + WS * S22, -m * ca * pS * S2],
           [-m * ca * pS * S1, -m * ca * pS * S2, m * ca]]
    Wxg = [WSg * S1 - bb, WSg * S2, -m * ca * pg]
    return W, Wg, Wgg, Wx, Wxx, Wxg


def yan_gamma0(l1, l2, phi, m, mu, bb=0.0):
    """Leading-order minimiser: the Newton start."""
    S = l1 + 1.0 / (l1 * l2)
    return (l1 * bb + m * math.sin(phi) / S) / mu


def yan_fibre(l1, l2, phi, m, mu, bb=0.0, cc=0.0, maxit=30, info=None):
    g = yan_gamma0(l1, l2, phi, m, mu, bb)
    for it in range(maxit):
        _, Wg, Wgg, *_ = yan_parts(l1, l2, phi, g, m, mu, bb, cc)
        if Wgg <= 0.0:
            raise ArithmeticError("W_gamma_gamma <= 0")
        dg = Wg / Wgg
        g -= dg
        if abs(dg) <= 1e-15 * max(abs(g), 1e-3):
            break
    if info is not None:
        info.append(it + 1)
    W, Wg, Wgg, Wx, Wxx, Wxg = yan_parts(l1, l2, phi, g, m, mu, bb, cc)
    return _reduce(W, Wx, Wxx, Wxg, Wgg, g)


FIBRE = {"zhao2019": zhao_fibre, "yan2023": yan_fibre}


def normal_fibre(model, l1, l2, phi, m):
    """Today's hmem magnet terms (fibre kept normal), for comparison."""
    l3 = 1.0 / (l1 * l2)
    if model == "zhao2019":
        return -m * l3 * math.cos(phi)
    return -m * math.cos(phi)
