"""Axisymmetric hard-magnetic elastomer membrane (docs/model.md sections 2-6) in DOLFINx.

Unknowns on the reference interval R in [0, 1]:  u = r/R (hoop stretch) and z, both
Lagrange P``degree`` (default P4).  Energy per reference volume / G

    W = ga/2 (l1^2 + l2^2 + l3^2 - 3)
      + sum_b gb/2 (l1^2 xi1^-2 + l2^2 xi2^-2 + l3^2 xi1^2 xi2^2 - 3) + W_mag,
    l1^2 = r'^2 + z'^2,  l2 = u,  l3 = 1/(l1 l2),  r' = u + R u',
    W_mag = kappa/2 l3^2 (qu2024) | -m l3 cos(phi) (zhao2019) | -m cos(phi) (yan2023),
    cos(phi) = r'/l1,

total potential  Pi = int_0^1 (W R + P r^2 z' / 2) dR  (= int W R dR - P V).
BCs: u(1) = k, z(1) = 0 (Dirichlet); the pole conditions are natural (weight R).
Residual and Jacobian come from ufl.derivative; Newton is PETSc SNES (NonlinearProblem).

Load control: P given.  Displacement control: z(0) = h is an extra Dirichlet condition and
P is the unknown that makes the pole reaction (the unconstrained residual of the z-equation
at the pole dof) vanish: a secant iteration on the scalar P around SNES solves.

Maxwell branches: xi1, xi2 live in a quadrature space (the same Gauss rule as the energy
integral); classic RK4 in time with an equilibrium solve at every stage.

Instability time: along the creep path at constant P, with P_eq(xi, h) the
displacement-controlled pressure for internal variables xi and pole height h,
    g = dt/dh = -dP_eq/dh / (dP_eq/dxi . xi_dot),   dxi/dt = xi_dot,
and g is smooth through the fold, where it vanishes: t(h) has its maximum t_c there.  The
path (t, h, xi) is integrated by classic RK4 in the arclength s of the curve (t, alpha h),
dt/ds = g / sqrt(g^2 + alpha^2), dh/ds = 1 / sqrt(g^2 + alpha^2) (uniform ds), until g
changes sign; a secant on the length of the last step puts g = 0 exactly.  g comes from the
linearized bordered system (two LU solves, `_dtdh_exact`); `_dtdh` (4-point differences of
converged solves) is kept as a cross-check (agrees to ~1e-11).

Relaxed wrinkling (wrinkling="relaxed", tension-field theory): W is replaced by its
relaxation, W(l1, nu) with nu > l2 the natural hoop width (dW/dl2(l1, nu) = 0) where the hoop
stress would be negative and the meridional stress there is positive, and the symmetric
meridional and slack states. Closed form for the energies without phi (no magnet, qu2024:
`_relaxed_closed`); for zhao2019/yan2023 nu is an extra unknown field with the pointwise
equation dW/dl2(l1, nu, phi, gamma) = 0 (taut and hoop-wrinkled states only). The dashpots
evolve with the material stretches. Zone boundaries: `wrinkled_zones` (roots of the
unrelaxed hoop stress at the geometric stretch), `fit_nodes` (a mesh node onto each), and
`graded_nodes` (meshes refined around them). See the README, "Relaxed wrinkling".
"""

from __future__ import annotations

import math
import time

import numpy as np

from common import RELAXED_SNES_OPTIONS, SNES_OPTIONS, SolveError, jit_options  # imports mpi4py first
from mpi4py import MPI

import basix
import basix.ufl
import dolfinx
import ufl
from dolfinx import fem
from dolfinx import mesh as dmesh
from dolfinx.fem.petsc import NonlinearProblem

MAGNET_MODELS = ("qu2024", "zhao2019", "yan2023")
# Not an hmem model: zhao2019 plus the transverse-shear relaxation -(m^2/2) sin^2(phi), the
# thin limit of the 3D Zhao energy when the material fibre may shear (see README).
# yan2023_shear_relaxed: -m cos(phi) - (m^2/2) sin^2(phi) / (l1 + l3)^2, the leading-order
# (in m) shear relaxation of the 3D polar-rotation energy.
DIAGNOSTIC_MODELS = ("zhao2019_shear_relaxed", "yan2023_shear_relaxed")
_counter = [0]


def _fd(fun, x0, eps):
    """4-point central difference of fun at x0 (error O(eps^4))."""
    f1p, f1m = fun(x0 + eps), fun(x0 - eps)
    f2p, f2m = fun(x0 + 2 * eps), fun(x0 - 2 * eps)
    return (8.0 * (f1p - f1m) - (f2p - f2m)) / (12.0 * eps)


def graded_nodes(ne, bands, ratio=1.25):
    """Mesh nodes on [0, 1]: cells of size 1/ne, and of size 1/(ne f) on each band
    (a, b, f), graded geometrically (cell-size ratio `ratio`) between the two sizes."""
    h = 1.0 / ne

    def size(x):
        s = h
        for a, b, f in bands:
            hf = h / f
            d = max(a - x, x - b, 0.0)           # distance to the band
            # geometric growth away from the band: cell n has size hf ratio^n and the
            # cells up to n cover hf (ratio^n - 1)/(ratio - 1)
            s = min(s, hf * (1.0 + d * (ratio - 1.0) / hf))
        return s

    xs = [0.0]
    while xs[-1] < 1.0:
        x = xs[-1]
        step = size(x)
        step = min(step, size(x + 0.5 * step))    # midpoint look-ahead into a band
        xs.append(x + step)
    if xs[-1] - xs[-2] < 0.5 * (xs[-2] - xs[-3]) or len(xs) < 3:
        xs.pop(-2)                                 # a sliver at the rim: merge it
    xs[-1] = 1.0
    return np.array(xs)


class Membrane:
    def __init__(self, ne, degree=4, k=1.0, magnet=None, coupling=0.0, branches=(),
                 qdeg=None, fibre="normal", gamma_degree=None, wrinkling="flagged",
                 natural_width=None, nodes=None):
        """fibre: "normal" (F N3 = l3 n, the closed forms of docs/model.md section 3) or
        "free" (zhao2019/yan2023 only: F N3 = l3 n + gamma t1 with the fibre shear gamma an
        extra unknown field, discontinuous P``gamma_degree``; see the README).

        wrinkling: "flagged" (plain membrane theory, the hoop stress may be negative) or
        "relaxed" (tension-field theory: the energy is replaced by its relaxation where a
        principal stress would be negative; see the README, "Relaxed wrinkling").
        natural_width (relaxed only): "closed" (the closed-form natural widths of the
        energies without phi: no magnet or qu2024) or "field" (the natural hoop width nu is
        an extra unknown, discontinuous P``degree``, with dW/dl2(l1, nu) = 0 pointwise; the
        only choice for zhao2019/yan2023). Default: "closed" where it exists.
        nodes: the mesh nodes (sorted, 0 and 1 included; ne + 1 of them) instead of the
        uniform mesh, e.g. graded toward a zone boundary."""
        t0 = time.perf_counter()
        _counter[0] += 1
        self.tag = f"m{_counter[0]}_"
        self.ne, self.degree, self.k = ne, degree, float(k)
        self.branches = [(float(f), float(tau)) for f, tau in branches]
        if fibre not in ("normal", "free"):
            raise ValueError(f"unknown fibre {fibre!r}")
        self.fibre = fibre
        # qu2024 (kappa/2 |F N3|^2) is minimised by the normal fibre: no shear field there
        self.free = fibre == "free" and magnet in ("zhao2019", "yan2023")
        if wrinkling not in ("flagged", "relaxed"):
            raise ValueError(f"unknown wrinkling {wrinkling!r}")
        self.wrinkling = wrinkling
        self.relaxed = wrinkling == "relaxed"
        closed_ok = magnet in (None, "qu2024")
        if natural_width is None:
            natural_width = "closed" if closed_ok else "field"
        if natural_width not in ("closed", "field"):
            raise ValueError(f"unknown natural_width {natural_width!r}")
        if self.relaxed and natural_width == "closed" and not closed_ok:
            raise ValueError(f"no closed-form natural width for {magnet}")
        self.natural_width = natural_width if self.relaxed else None
        self.nu_field = self.relaxed and natural_width == "field"
        self.msh = dmesh.create_interval(MPI.COMM_SELF, ne, [0.0, 1.0])
        # vertex order of the geometry array, pole to rim (the interval mesh may permute it)
        self.node_order = np.argsort(self.msh.geometry.x[:, 0], kind="stable")
        if nodes is not None:
            nodes = np.asarray(nodes, dtype=float)
            if (nodes.shape != (ne + 1,) or nodes[0] != 0.0 or nodes[-1] != 1.0
                    or np.any(np.diff(nodes) <= 0)):
                raise ValueError("nodes: ne + 1 increasing values from 0 to 1")
            self.msh.geometry.x[self.node_order, 0] = nodes
        Pk = basix.ufl.element("Lagrange", "interval", degree, shape=(2,))
        parts = [Pk]
        if self.free:
            gdeg = degree if gamma_degree is None else gamma_degree
            self.gamma_degree = gdeg
            parts.append(basix.ufl.element("Lagrange", "interval", gdeg, discontinuous=True))
        if self.nu_field:
            parts.append(basix.ufl.element("Lagrange", "interval", degree, discontinuous=True))
        if len(parts) > 1:
            self.V = fem.functionspace(self.msh, basix.ufl.mixed_element(parts))
            self.Vd = self.V.sub(0)
        else:
            self.V = fem.functionspace(self.msh, Pk)
            self.Vd = self.V
        self.w = fem.Function(self.V)
        qdeg = qdeg or 2 * degree + 4
        self.qdeg = qdeg
        md = {"quadrature_degree": qdeg, "quadrature_scheme": "default"}
        dx = ufl.Measure("dx", domain=self.msh, metadata=md)
        self.Q = fem.functionspace(self.msh, basix.ufl.quadrature_element(
            "interval", value_shape=(), scheme="default", degree=qdeg))
        # internal variables per branch: (xi1, xi2) = sqrt of the viscous Cv_11, Cv_22;
        # free fibre: also Cv_13 (Cv_33 from det Cv = 1)
        self.xi = []
        for _ in self.branches:
            x1, x2 = fem.Function(self.Q), fem.Function(self.Q)
            x1.x.array[:] = 1.0
            x2.x.array[:] = 1.0
            if self.free:
                self.xi.append((x1, x2, fem.Function(self.Q)))
            else:
                self.xi.append((x1, x2))

        X = ufl.SpatialCoordinate(self.msh)[0]
        nu = None
        if len(parts) > 1:
            sp = ufl.split(self.w)
            wd = sp[0]
            u, z = wd[0], wd[1]
            gam = sp[1] if self.free else None
            nu = sp[-1] if self.nu_field else None
        else:
            u, z = self.w[0], self.w[1]
            gam = None
        rp = u + X * u.dx(0)
        zp = z.dx(0)
        ga = 1.0 - sum(f for f, _ in self.branches)
        self.coupling = float(coupling)
        c = self.cc = fem.Constant(self.msh, self.coupling)
        self.magnet = magnet
        if magnet not in (None,) + MAGNET_MODELS + DIAGNOSTIC_MODELS:
            raise ValueError(f"unknown magnet model {magnet!r}")

        def F3d(rp, zp, u, gam):
            """3D deformation gradient, rows (r, theta, z), columns (R, Theta, Z):
            F E_R = (r', 0, z'), F E_Theta = u e_theta, F N3 = d = l3 n + gam t1 with
            t1 = (cos phi, sin phi), n = (-sin phi, cos phi) in (r, z); det F = 1."""
            l1 = ufl.sqrt(rp**2 + zp**2)
            l3 = 1.0 / (l1 * u)
            co, si = rp / l1, zp / l1
            dr = -l3 * si + gam * co
            dz = l3 * co + gam * si
            return ufl.as_matrix([[rp, 0.0, dr], [0.0, u, 0.0], [zp, 0.0, dz]])

        def energy_free(rp, zp, u, gam):
            """W from the 3D energies with the sheared fibre (free fibre)."""
            F = F3d(rp, zp, u, gam)
            C = F.T * F
            W = ga / 2 * (ufl.tr(C) - 3)
            for (f, _), (x1, x2, c13) in zip(self.branches, self.xi):
                A, B = x1**2, x2**2
                D = (1.0 / B + c13**2) / A          # Cv_33 from det Cv = 1
                Cvi = ufl.as_matrix([[B * D, 0.0, -B * c13], [0.0, 1.0 / B, 0.0],
                                     [-B * c13, 0.0, B * A]])
                W += f / 2 * (ufl.inner(C, Cvi) - 3)
            if magnet == "zhao2019":
                W += -c * F[2, 2]                    # -m (F N3).e_z
            elif magnet == "yan2023":
                # polar rotation of the meridional block [[F_rR, F_rZ], [F_zR, F_zZ]]:
                # angle theta = atan2(F_zR - F_rZ, F_rR + F_zZ); (R N3).e_z = cos(theta)
                a = F[0, 0] + F[2, 2]
                b = F[2, 0] - F[0, 2]
                W += -c * a / ufl.sqrt(a**2 + b**2)
            return W, C

        def energy(rp, zp, u):
            """W(r', z', l2 = u) per reference volume / G."""
            l1s = rp**2 + zp**2
            l2s = u**2
            l3s = 1.0 / (l1s * l2s)
            W = ga / 2 * (l1s + l2s + l3s - 3)
            for (f, _), (x1, x2) in zip(self.branches, self.xi):
                W += f / 2 * (l1s / x1**2 + l2s / x2**2 + l3s * x1**2 * x2**2 - 3)
            if magnet == "qu2024":
                W += 0.5 * c * l3s
            elif magnet == "zhao2019":
                W += -c * rp / (l1s * u)          # -m l3 cos(phi) = -m r'/(l1^2 l2)
            elif magnet == "yan2023":
                W += -c * rp / ufl.sqrt(l1s)      # -m cos(phi)
            elif magnet == "yan2023_shear_relaxed":
                l1 = ufl.sqrt(l1s)
                W += -c * rp / l1 - 0.5 * c**2 * zp**2 / l1s / (l1 + 1.0 / (l1 * u))**2
            elif magnet == "zhao2019_shear_relaxed":
                W += -c * rp / (l1s * u) - 0.5 * c**2 * zp**2 / l1s
            return W

        l1s = rp**2 + zp**2
        l2s = u**2
        l3s = 1.0 / (l1s * l2s)
        uv = ufl.variable(u)
        if self.free:
            W, C3 = energy_free(rp, zp, u, gam)
            # total hoop Cauchy stress / G: sigma2 = l2 dW/dl2 at fixed (r', z', gamma)
            sigma2 = u * ufl.diff(energy_free(rp, zp, uv, gam)[0], uv)
        else:
            W = energy(rp, zp, u)
            # total hoop Cauchy stress / G: sigma2 = l2 dW/dl2 at fixed (r', z')
            sigma2 = u * ufl.diff(energy(rp, zp, uv), uv)
        # sigma2 is the unrelaxed hoop stress at the geometric stretch in both modes: its
        # roots are the zone boundaries (the indicator of `wrinkled_zones`).
        self.P = fem.Constant(self.msh, 0.0)
        self.relax = fem.Constant(self.msh, 1.0)   # relaxed: homotopy parameter
        r = X * u
        v = ufl.TestFunction(self.V)
        self.material = None     # (l1^2, l2^2, l3^2) or C of the material, relaxed only
        if not self.relaxed:
            Pi = (W * X + 0.5 * self.P * r**2 * zp) * dx
            F = ufl.derivative(Pi, self.w, v)
        elif not self.nu_field:
            # closed form: W(r', z', l2) relaxed pointwise (_relaxed_closed); the homotopy
            # (1 - relax) W + relax W_relaxed continues from the flagged solution (relax = 0)
            Wr, state, mat, W_of_u = self._relaxed_closed(rp, zp, u, ga, c)
            W = (1.0 - self.relax) * W + self.relax * Wr
            Pi = (W * X + 0.5 * self.P * r**2 * zp) * dx
            F = ufl.derivative(Pi, self.w, v)
            self.material = mat
            self.state_ufl = state
            self.sigma2_relaxed = u * ufl.diff(W_of_u(uv), uv)
        else:
            # nu an unknown: the energy at the material hoop stretch max(l2, nu), varied in
            # (u, z, gamma) at fixed nu (exact: dW/dl2 = 0 at nu where nu is used, so the
            # chain-rule term through nu vanishes), plus the pointwise natural-width equation
            # dW/dl2(l1, nu) = 0 (L2-projected on the DG space of nu).
            Vn = self.V.sub(len(parts) - 1).collapse()[0]
            nu0 = fem.Function(Vn)                       # stand-in for nu while varying
            if self.free:
                def W_at(l2):
                    return energy_free(rp, zp, l2, gam)[0]
            else:
                def W_at(l2):
                    return energy(rp, zp, l2)
            Wh = self.relax * W_at(ufl.max_value(nu0, u)) + (1.0 - self.relax) * W_at(u)
            Pi0 = (Wh * X + 0.5 * self.P * r**2 * zp) * dx
            F0 = ufl.algorithms.apply_derivatives.apply_derivatives(
                ufl.algorithms.apply_algebra_lowering.apply_algebra_lowering(
                    ufl.derivative(Pi0, self.w, v)))
            F = ufl.replace(F0, {nu0: nu})
            nuv = ufl.variable(nu)
            psi = ufl.split(v)[-1]
            F = F + ufl.diff(W_at(nuv), nuv) * psi * dx
            nuh = ufl.max_value(nu, u)
            self.state_ufl = ufl.conditional(ufl.gt(nu, u), 1.0, 0.0)
            # meridional stress at the material stretches, dW/dl1 at fixed (phi, l2, gamma)
            # = (r' dW/dr' + z' dW/dz')/l1: must stay > 0 (no meridional wrinkles or
            # slack in this form; checked after every equilibrium)
            rpv, zpv = ufl.variable(rp), ufl.variable(zp)
            Wm = (energy_free(rpv, zpv, nuh, gam)[0] if self.free
                  else energy(rpv, zpv, nuh))
            self.s1_material = (rp * ufl.diff(Wm, rpv) + zp * ufl.diff(Wm, zpv)) / ufl.sqrt(l1s)
            self.sigma2_relaxed = ufl.conditional(ufl.gt(nu, u), 0.0, sigma2)
            if self.free:
                self.material = energy_free(rp, zp, nuh, gam)[1]
            else:
                self.material = ufl.as_vector([l1s, nuh**2, 1.0 / (l1s * nuh**2)])
            self.nu_ufl = nu
        J = ufl.derivative(F, self.w, ufl.TrialFunction(self.V))

        # boundary conditions
        fdim = 0
        rim = dmesh.locate_entities_boundary(self.msh, fdim, lambda x: np.isclose(x[0], 1.0))
        pole = dmesh.locate_entities_boundary(self.msh, fdim, lambda x: np.isclose(x[0], 0.0))
        self.kc = fem.Constant(self.msh, self.k)
        self.hc = fem.Constant(self.msh, 0.1)
        zero = fem.Constant(self.msh, 0.0)
        Vd = self.Vd
        d_u1 = fem.locate_dofs_topological(Vd.sub(0), fdim, rim)
        d_z1 = fem.locate_dofs_topological(Vd.sub(1), fdim, rim)
        d_z0 = fem.locate_dofs_topological(Vd.sub(1), fdim, pole)
        bc_rim = [fem.dirichletbc(self.kc, d_u1, Vd.sub(0)),
                  fem.dirichletbc(zero, d_z1, Vd.sub(1))]
        bc_pole = fem.dirichletbc(self.hc, d_z0, Vd.sub(1))
        jo = jit_options()
        opts = RELAXED_SNES_OPTIONS if self.relaxed else SNES_OPTIONS
        self.load_problem = NonlinearProblem(F, self.w, bcs=bc_rim, J=J,
                                             petsc_options_prefix=self.tag + "load_",
                                             petsc_options=opts, jit_options=jo)
        self.disp_problem = NonlinearProblem(F, self.w, bcs=bc_rim + [bc_pole], J=J,
                                             petsc_options_prefix=self.tag + "disp_",
                                             petsc_options=opts, jit_options=jo)
        self.F_form = fem.form(F, jit_options=jo)
        self.J_form = fem.form(J, jit_options=jo)
        self.bcs_disp = bc_rim + [bc_pole]
        self.bc_dofs = np.concatenate([bc.dof_indices()[0] for bc in self.bcs_disp])
        # directional derivative of the residual with respect to the internal variables
        self.dxi = []
        dF = None
        for xt in (self.xi if not self.relaxed else []):   # t_c: unrelaxed only
            ds_ = tuple(fem.Function(self.Q) for _ in xt)
            self.dxi.append(ds_)
            for x, d in zip(xt, ds_):
                term = ufl.derivative(F, x, d)
                dF = term if dF is None else dF + term
        self.dF_xi_form = fem.form(dF, jit_options=jo) if dF is not None else None
        self._ksp = None
        self.vol_form = fem.form(-math.pi * r**2 * zp * dx, jit_options=jo)

        # pole dofs (unrolled indices into w.x.array)
        Vu, mu = Vd.sub(0).collapse()
        Vz, mz = Vd.sub(1).collapse()
        mu, mz = np.asarray(mu).ravel(), np.asarray(mz).ravel()
        iu = int(np.argmin(np.abs(Vu.tabulate_dof_coordinates()[:, 0])))
        iz = int(np.argmin(np.abs(Vz.tabulate_dof_coordinates()[:, 0])))
        self.dof_u0 = int(mu[iu])
        self.dof_z0 = int(mz[iz])
        self.Xz = Vz.tabulate_dof_coordinates()[:, 0].copy()
        self.mu, self.mz = np.asarray(mu), np.asarray(mz)
        if self.nu_field:
            self.mnu = np.asarray(self.V.sub(len(parts) - 1).collapse()[1]).ravel()

        # stretches at the quadrature points of Q
        pts, _ = basix.make_quadrature(basix.CellType.interval, qdeg)
        self.nq = pts.shape[0]
        self.cells = np.arange(self.msh.topology.index_map(1).size_local, dtype=np.int32)
        if self.free:
            # C = F^T F in (R, Theta, Z): C_11, C_22, C_13 (= l1 gamma), C_33 (= l3^2 + gamma^2)
            # relaxed: the C of the material (hoop stretch max(l2, nu)), which the dashpots see
            if self.material is not None:
                C3 = self.material
            self.stretch_expr = fem.Expression(
                ufl.as_vector([C3[0, 0], C3[1, 1], C3[0, 2], C3[2, 2]]), pts, jit_options=jo)
            self.gamma_expr = fem.Expression(gam, pts, jit_options=jo)
        else:
            mat = self.material if self.material is not None else ufl.as_vector(
                [l1s, l2s, l3s])
            self.stretch_expr = fem.Expression(mat, pts, jit_options=jo)
        if self.relaxed:
            self.state_expr = fem.Expression(self.state_ufl, pts, jit_options=jo)
            self.sigma2_relaxed_expr = fem.Expression(self.sigma2_relaxed, pts,
                                                      jit_options=jo)
            if self.nu_field:
                self.s1_material_expr = fem.Expression(self.s1_material, pts, jit_options=jo)
        self.q_pts = pts[:, 0].copy()
        self.qdofs = self.Q.dofmap.list[self.cells]          # (ncells, nq)
        self.rim_expr = fem.Expression(ufl.as_vector([rp, zp, X]), np.array([[0.0], [1.0]]),
                                       jit_options=jo)
        self.sigma2_expr = fem.Expression(sigma2, pts, jit_options=jo)
        # the zone indicator: the unrelaxed hoop stress at the geometric stretch at the
        # quadrature points (where the dashpot variables live), interpolated per cell
        self.ind_expr = self.sigma2_expr
        self.ind_pts = self.q_pts
        # Make sure everything is compiled now (compile time measured separately).
        fem.assemble_scalar(self.vol_form)
        self.compile_seconds = time.perf_counter() - t0
        self.P_now = 0.0
        self.snes_solves = 0
        self.tangent = "exact"   # or "fd" (4-point differences of converged solves)

    def _relaxed_closed(self, rp, zp, u, ga, c):
        """Tension-field relaxation of the energies without phi (no magnet, qu2024).

        Spring, branches and the qu2024 term all have the form g/2 (a l1^2 + b l2^2 +
        c l1^-2 l2^-2 - 3) (docs/model.md section 3), so W = (A l1^2 + B l2^2 + C l1^-2
        l2^-2)/2 - W0 with A = ga + sum gb xi1^-2, B = ga + sum gb xi2^-2, C = ga +
        sum gb xi1^2 xi2^2 + kappa, W0 = 3/2 (ga + sum gb). Then
          dW/dl2 = B l2 - C l1^-2 l2^-3 = 0  at  nu2 = (C/B)^(1/4) l1^(-1/2)   (hoop width)
          dW/dl1 = 0                          at  nu1 = (C/A)^(1/4) l2^(-1/2)   (meridional)
        and the four states (W_h = W(l1, nu2) etc.):
          taut        l2 >= nu2 and l1 >= nu1             W
          wrinkled    l2 < nu2, dW/dl1(l1, nu2) = A l1 - sqrt(BC)/l1^2 > 0
                                                         W_h = (A l1^2 + 2 sqrt(BC)/l1)/2 - W0
          meridional  l1 < nu1, dW/dl2(nu1, l2) = B l2 - sqrt(AC)/l2^2 > 0
                                                         W_m = (B l2^2 + 2 sqrt(AC)/l2)/2 - W0
          slack       otherwise                         W_s = 3/2 (ABC)^(1/3) - W0
        (the unloaded minimum: A l1^2 = B l2^2 = C l1^-2 l2^-2 = (ABC)^(1/3)). Wrinkled and
        meridional exclude each other (each needs the other stretch above its slack value).
        Returns (W, state code 0/1/2/3, material (l1^2, l2^2, l3^2), W as a function of l2
        at this point's state), all UFL."""
        A, B, C, W0 = ga, ga, ga + (c if self.magnet == "qu2024" else 0.0), 1.5 * ga
        for (f, _), (x1, x2) in zip(self.branches, self.xi):
            A = A + f / x1**2
            B = B + f / x2**2
            C = C + f * x1**2 * x2**2
            W0 = W0 + 1.5 * f
        l1 = ufl.sqrt(rp**2 + zp**2)

        def parts(l2):
            nu2 = (C / B) ** 0.25 / ufl.sqrt(l1)
            nu1 = (C / A) ** 0.25 / ufl.sqrt(l2)
            taut = ufl.And(ufl.ge(l2, nu2), ufl.ge(l1, nu1))
            wrinkled = ufl.And(ufl.lt(l2, nu2), ufl.gt(A * l1**3, ufl.sqrt(B * C)))
            meridional = ufl.And(ufl.lt(l1, nu1), ufl.gt(B * l2**3, ufl.sqrt(A * C)))
            Wt = 0.5 * (A * l1**2 + B * l2**2 + C / (l1**2 * l2**2)) - W0
            Wh = 0.5 * (A * l1**2 + 2.0 * ufl.sqrt(B * C) / l1) - W0
            Wm = 0.5 * (B * l2**2 + 2.0 * ufl.sqrt(A * C) / l2) - W0
            Ws = 1.5 * (A * B * C) ** (1.0 / 3.0) - W0
            W = ufl.conditional(taut, Wt, ufl.conditional(
                wrinkled, Wh, ufl.conditional(meridional, Wm, Ws)))
            return W, taut, wrinkled, meridional, nu1, nu2

        W, taut, wrinkled, meridional, nu1, nu2 = parts(u)
        state = ufl.conditional(taut, 0.0, ufl.conditional(
            wrinkled, 1.0, ufl.conditional(meridional, 2.0, 3.0)))
        s3 = (A * B * C) ** (1.0 / 3.0)
        l1m = ufl.conditional(taut, l1, ufl.conditional(
            wrinkled, l1, ufl.conditional(meridional, nu1, ufl.sqrt(s3 / A))))
        l2m = ufl.conditional(taut, u, ufl.conditional(
            wrinkled, nu2, ufl.conditional(meridional, u, ufl.sqrt(s3 / B))))
        mat = ufl.as_vector([l1m**2, l2m**2, 1.0 / (l1m**2 * l2m**2)])
        return W, state, mat, lambda l2: parts(l2)[0]

    # ------------------------------------------------------------------ basics
    def set_initial_dome(self, h0):
        Xu = self.Xz  # same dof coordinates for both components
        self.w.x.array[self.mu] = self.k
        self.w.x.array[self.mz] = h0 * (1.0 - Xu**2)
        if self.nu_field:
            self.w.x.array[self.mnu] = self.k     # natural width: a start near it
        self.w.x.scatter_forward()

    def _run(self, problem, what):
        if self.relaxed:
            # globalized phase: backtracking on |F| to a residual of 1e-9 (the relaxed
            # energy switches state between iterates; full steps can cycle), then the
            # plain Newton phase below to round-off (where backtracking would stall)
            snes = problem.solver
            ls = snes.getLineSearch()
            tol = snes.getTolerances()
            ls.setType("bt")
            snes.setTolerances(rtol=1e-30, atol=1e-9, stol=1e-30, max_it=200)
            w0 = self.w.x.array.copy()
            problem.solve()
            self.snes_solves += 1
            if not np.all(np.isfinite(self.w.x.array)):
                self.w.x.array[:] = w0
            ls.setType("basic")
            snes.setTolerances(*tol)
        problem.solve()
        self.snes_solves += 1
        reason = problem.solver.getConvergedReason()
        its = problem.solver.getIterationNumber()
        if reason <= 0 or not np.all(np.isfinite(self.w.x.array)):
            raise SolveError(f"SNES failed ({what}): converged reason {reason} after {its} "
                             f"iterations; P={self.P.value}, h={self.hc.value}")
        self.w.x.scatter_forward()
        return its

    def pole_height(self):
        return float(self.w.x.array[self.dof_z0])

    def pole_stretch(self):
        return float(self.w.x.array[self.dof_u0])

    def volume(self):
        return float(fem.assemble_scalar(self.vol_form))

    def rim_angle_deg(self):
        """-phi(1) in degrees: 90 = vertical at the rim, > 90 = overhanging (r'(1) < 0)."""
        a = self.rim_expr.eval(self.msh, self.cells).reshape(len(self.cells), 2, 3)
        idx = np.argmax(a[:, 1, 2])
        rp, zp = a[idx, 1, 0], a[idx, 1, 1]
        return float(math.degrees(math.atan2(-zp, rp))), float(rp)

    def min_hoop_stress(self):
        """min of sigma2 over the quadrature points (< 0: a wrinkling region)."""
        a = self.sigma2_expr.eval(self.msh, self.cells)
        return float(np.min(a))

    # -------------------------------------------------------- relaxed wrinkling
    def _cell_ends(self):
        """Physical coordinates of local vertices 0 and 1 of every cell."""
        x = self.msh.geometry.x[:, 0]
        dm = self.msh.geometry.dofmaps[0][self.cells]
        return x[dm[:, 0]], x[dm[:, 1]]

    def nodes(self):
        """The mesh nodes, pole to rim."""
        return self.msh.geometry.x[self.node_order, 0].copy()

    def _leaf_spaces(self):
        """(collapsed scalar space, indices into w.x.array) of every scalar part of w."""
        if not hasattr(self, "_leaves"):
            subs = [self.Vd.sub(0), self.Vd.sub(1)]
            n = self.V.num_sub_spaces if self.V is not self.Vd else 0
            subs += [self.V.sub(i) for i in range(1, n)]
            self._leaves = []
            for sub in subs:
                Vs, mp = sub.collapse()
                self._leaves.append((Vs, np.asarray(mp).ravel()))
        return self._leaves

    def set_nodes(self, nodes):
        """Moves the mesh nodes to `nodes`, carrying the current solution over as the
        same function of R (each cell's Lagrange interpolant of the old mesh evaluated at
        the new dof points): keeping the dof values instead would stretch the solution in
        the moved cells, which can leave whole cells slack (no stiffness)."""
        old = self.nodes()
        leaves = self._leaf_spaces()
        before = []
        for Vs, mp in leaves:
            dm = Vs.dofmap.list[self.cells]
            X = Vs.tabulate_dof_coordinates()[:, 0]
            before.append((X[dm], self.w.x.array[mp][dm]))
        self.msh.geometry.x[self.node_order, 0] = nodes
        for (Vs, mp), (Xo, Vo) in zip(leaves, before):
            dm = Vs.dofmap.list[self.cells]
            Xn = Vs.tabulate_dof_coordinates()[:, 0]
            vals = self.w.x.array[mp].copy()
            for c in self.cells:
                for d in dm[c]:
                    x = Xn[d]
                    # the old cell containing x: this cell if it still does (DG end
                    # values stay with their cell), else the neighbour that does
                    j = int(np.clip(np.searchsorted(old, x) - 1, 0, len(old) - 2))
                    cands = [c] + [q for q in (j - 1, j, j + 1) if 0 <= q < len(self.cells)]
                    for q in cands:
                        lo, hi = Xo[q].min(), Xo[q].max()
                        if lo - 1e-15 <= x <= hi + 1e-15:
                            break
                    xs, ys = Xo[q], Vo[q]
                    # Lagrange interpolant through the old cell's dof points
                    v = 0.0
                    for i in range(len(xs)):
                        li = 1.0
                        for k in range(len(xs)):
                            if k != i:
                                li *= (x - xs[k]) / (xs[i] - xs[k])
                        v += ys[i] * li
                    vals[d] = v
            self.w.x.array[mp] = vals
        self.w.x.scatter_forward()

    def states_q(self):
        """(R, state code, cell) at every quadrature point, sorted by R. Relaxed: 0 taut,
        1 wrinkled across the hoop, 2 across the meridian, 3 slack; flagged: 1 where the
        hoop stress sigma2 < 0, else 0."""
        if self.relaxed:
            code = self.state_expr.eval(self.msh, self.cells)
        else:   # flagged: the zone is sigma2 < 0
            code = (self.sigma2_expr.eval(self.msh, self.cells) < 0.0).astype(float)
        code = code.reshape(len(self.cells), self.nq)
        x0, x1 = self._cell_ends()
        R = x0[:, None] + (x1 - x0)[:, None] * self.q_pts[None, :]
        cell = np.repeat(self.cells[:, None], self.nq, axis=1)
        order = np.argsort(R.ravel(), kind="stable")
        return R.ravel()[order], np.rint(code.ravel()[order]).astype(int), cell.ravel()[order]

    def _indicator_root(self, c, Ra, Rb, g):
        """Root of the interpolant (degree nq - 1) of the indicator of cell c between
        the radii Ra and Rb (None if it does not change sign there)."""
        x0, x1 = self._cell_ends()
        a, b = x0[c], x1[c]
        p = np.polynomial.Chebyshev.fit(self.ind_pts, g[c], self.nq - 1, domain=[0.0, 1.0])
        ta, tb = (Ra - a) / (b - a), (Rb - a) / (b - a)
        fa, fb = p(ta), p(tb)
        if not (fa * fb <= 0.0):
            return None
        for _ in range(200):              # bisection to round-off, then a secant polish
            tm = 0.5 * (ta + tb)
            fm = p(tm)
            if fm == 0.0 or abs(tb - ta) < 1e-15:
                break
            if fa * fm < 0:
                tb, fb = tm, fm
            else:
                ta, fa = tm, fm
        t = ta - fa * (tb - ta) / (fb - fa) if fb != fa else 0.5 * (ta + tb)
        return float(a + (b - a) * t)

    def wrinkled_zones(self, state=1):
        """Intervals of R in the given state (1: wrinkled across the hoop; flagged: where
        sigma2 < 0). An end between a taut and a wrinkled quadrature point is the root of
        the unrelaxed hoop stress at the geometric stretch (the indicator, smooth on the
        taut side): first located in the cells of the two points, then extrapolated from
        the two nearest cells wholly on the taut side of it (degree-4 least squares over
        their 2 x nq points). The cell holding the boundary is skipped because the relaxed
        energy is only C1 there, so its FE fields (and the indicator) are only O(h) accurate
        in it when the boundary is not a node. Other ends (slack, meridional) are
        midpoints."""
        R, code, cell = self.states_q()
        g = self.ind_expr.eval(self.msh, self.cells).reshape(len(self.cells), self.nq)
        x0, x1 = self._cell_ends()
        lo, hi = np.minimum(x0, x1), np.maximum(x0, x1)
        Rq = x0[:, None] + (x1 - x0)[:, None] * self.q_pts[None, :]
        order = np.argsort(lo)
        inside = code == state

        def end(i_out, i_in):
            if not (code[i_out] == 0 and state == 1):
                return 0.5 * (R[i_out] + R[i_in])
            b0 = None
            for c in (cell[i_out], cell[i_in]):
                b0 = self._indicator_root(c, R[i_out], R[i_in], g)
                if b0 is not None:
                    break
            if b0 is None:
                return 0.5 * (R[i_out] + R[i_in])
            left = R[i_out] < R[i_in]            # the taut side is toward smaller R
            # (a cell ending within 1e-9 of b0: a node fitted onto the boundary)
            side = [c for c in (order if not left else order[::-1])
                    if (hi[c] <= b0 + 1e-9 if left else lo[c] >= b0 - 1e-9)][:2]
            if len(side) < 2 or not np.all([np.all(code[cell == c] == 0) for c in side]):
                return b0
            xs = np.concatenate([Rq[c] for c in side])
            ys = np.concatenate([g[c] for c in side])
            p = np.polynomial.Polynomial.fit(xs, ys, 4)
            roots = [r.real for r in p.roots() if abs(r.imag) < 1e-9 * max(1.0, abs(r))]
            near = [r for r in roots if abs(r - b0) <= (hi[cell[i_in]] - lo[cell[i_in]])
                    + abs(R[i_in] - R[i_out])]
            return float(min(near, key=lambda r: abs(r - b0))) if near else b0

        zones, start = [], None
        for i in range(len(R)):
            if inside[i] and start is None:
                start = 0.0 if i == 0 else end(i - 1, i)
            elif not inside[i] and start is not None:
                zones.append([start, end(i, i - 1)])
                start = None
        if start is not None:
            zones.append([start, 1.0])
        return zones

    def check_relaxed(self):
        """The field form (nu an unknown) models taut and hoop-wrinkled points only: refuse
        a state with a non-positive meridional stress at the material stretches."""
        if self.nu_field:
            s1 = self.s1_material_expr.eval(self.msh, self.cells)
            if np.min(s1) <= 0.0:
                raise SolveError(f"meridional stress {np.min(s1):.3e} <= 0 at the material "
                                 "stretches: slack or meridional wrinkles, not modelled by "
                                 "the natural-width field")

    def fit_nodes(self, resolve, tol=1e-10, maxit=40):
        """Moves the mesh node nearest to every interior zone boundary onto it and solves
        again (resolve()), until the boundaries move by less than tol: with a node on each
        boundary the solution is smooth in every cell (the relaxed energy is only C1 across
        a boundary), and P``degree`` keeps its full order. Returns (iterations, last move)."""
        last = None
        self.fit_history = []
        for it in range(maxit):
            bs = [b for zz in self.wrinkled_zones() for b in zz if 0.0 < b < 1.0]
            xs = self.nodes()
            move = 0.0
            for b in bs:
                j = int(np.argmin(np.abs(xs - b)))
                j = min(max(j, 1), len(xs) - 2)
                if not (xs[j - 1] < b < xs[j + 1]):
                    raise SolveError(f"zone boundary {b} cannot take node {j}")
                move = max(move, abs(xs[j] - b))
                xs[j] = b
            self.fit_history.append(bs)
            if move <= tol:
                return it, move
            self.set_nodes(xs)
            resolve()
            last = move
        raise SolveError(f"zone boundary fit did not converge (last move {last})")

    def min_hoop_stress_relaxed(self):
        """min over the quadrature points of the hoop Cauchy stress of the relaxed energy
        (>= 0 up to round-off: 0 in a wrinkled zone)."""
        return float(np.min(self.sigma2_relaxed_expr.eval(self.msh, self.cells)))

    def stretches_q(self):
        """(l1^2, l2^2, l3^2) at the dofs of Q (arrays in Q dof order)."""
        nc = 4 if self.free else 3
        a = self.stretch_expr.eval(self.msh, self.cells).reshape(len(self.cells), self.nq, nc)
        out = np.empty((nc, self.Q.dofmap.index_map.size_local))
        for j in range(nc):
            out[j, self.qdofs.ravel()] = a[:, :, j].ravel()
        return out

    def max_abs_gamma(self):
        """max |gamma| over the quadrature points (free fibre), else 0."""
        if not self.free:
            return 0.0
        return float(np.max(np.abs(self.gamma_expr.eval(self.msh, self.cells))))

    def get_xi(self):
        return [np.array([x.x.array.copy() for x in xt]) for xt in self.xi]

    def set_xi(self, xs):
        for xt, a in zip(self.xi, xs):
            for x, ai in zip(xt, a):
                x.x.array[:] = ai

    def xi_rates(self):
        if self.free:
            return self._xi_rates_free()
        l1s, l2s, l3s = self.stretches_q()
        out = []
        for (f, tau), (x1, x2) in zip(self.branches, self.xi):
            a, b = x1.x.array, x2.x.array
            e1, e2, e3 = l1s / a**2, l2s / b**2, l3s * a**2 * b**2
            out.append(np.array([a / (6 * tau) * (2 * e1 - e2 - e3),
                                 b / (6 * tau) * (2 * e2 - e1 - e3)]))
        return out

    def _xi_rates_free(self):
        """The 3D Maxwell law dCv/dt = (C - I1e/3 Cv)/tau, I1e = tr(C Cv^-1), for
        Cv = [[A, 0, c], [0, B, 0], [c, 0, D]] (A = xi1^2, B = xi2^2, D from det Cv = 1);
        rates of (xi1, xi2, c): dxi1/dt = dA/dt / (2 xi1), dxi2/dt = dB/dt / (2 xi2)."""
        C11, C22, C13, C33 = self.stretches_q()
        out = []
        for (f, tau), (x1, x2, c13) in zip(self.branches, self.xi):
            a, b, c = x1.x.array, x2.x.array, c13.x.array
            A, B = a * a, b * b
            D = (1.0 / B + c * c) / A
            I1e = B * D * C11 - 2.0 * B * c * C13 + B * A * C33 + C22 / B
            out.append(np.array([(C11 - I1e / 3 * A) / (2 * tau * a),
                                 (C22 - I1e / 3 * B) / (2 * tau * b),
                                 (C13 - I1e / 3 * c) / tau]))
        return out

    # ------------------------------------------------------------- load control
    def solve_load(self, P):
        self.P.value = P
        self.P_now = P
        self._run(self.load_problem, "load control")

    # ----------------------------------------------------- displacement control
    def reaction(self):
        b = fem.assemble_vector(self.F_form)
        return float(b.array[self.dof_z0])

    def _solve_h_at_P(self, P):
        self.P.value = P
        self._run(self.disp_problem, "displacement control")
        return self.reaction()

    def solve_height(self, h, P0, P1=None, rtol=1e-13, maxit=40):
        """Pressure P and state with pole height h: secant on the pole reaction."""
        self.hc.value = h
        if P1 is None:
            P1 = P0 * (1 + 1e-4) + 1e-6
        w0 = self.w.x.array.copy()
        f0 = self._solve_h_at_P(P0)
        f1 = self._solve_h_at_P(P1)
        for it in range(maxit):
            if f1 == f0:
                break
            P2 = P1 - f1 * (P1 - P0) / (f1 - f0)
            P0, f0 = P1, f1
            P1 = P2
            f1 = self._solve_h_at_P(P1)
            if abs(P1 - P0) <= rtol * abs(P1) + 1e-300 or f1 == 0.0:
                break
        else:
            self.w.x.array[:] = w0
            raise SolveError(f"pressure secant did not converge at h={h}")
        self.P_now = P1
        return P1

    # ------------------------------------------------------------------ paths
    def start(self, h0=0.1, P_guess=None):
        self.set_initial_dome(h0)
        if P_guess is None:
            P_guess = 0.015 + 2.0 * (self.k - 1.0) * h0
        return self.solve_height(h0, P_guess, P_guess * 1.2)

    def trace(self, dh=0.05, h_start=0.1, stop=None, hmax=5.0):
        """Displacement-controlled path from a small dome. Yields (h, P, state) lists."""
        hs, Ps, ws = [], [], []
        P = self.start(h_start)
        hs.append(h_start), Ps.append(P), ws.append(self.w.x.array.copy())
        h = h_start
        while h < hmax:
            h = h + dh
            if len(Ps) >= 2:
                Pg = 2 * Ps[-1] - Ps[-2]
                self.w.x.array[:] = 2 * ws[-1] - ws[-2]
                P = self.solve_height(h, Pg, Pg + 1e-4 * dh)
            else:
                P = self.solve_height(h, Ps[-1], Ps[-1] * 1.05 + 1e-6)
            hs.append(h), Ps.append(P), ws.append(self.w.x.array.copy())
            if stop is not None and stop(hs, Ps):
                break
        return hs, Ps, ws

    def equilibrium(self, Ptarget, dh=0.05, ramp_steps=8, fit=False):
        """Load-controlled equilibrium on the stable (first) branch at Ptarget.

        Relaxed: the field-free path with the flagged energy (relax = 0; the field-free
        membrane is taut, where the two energies agree), then the relaxed energy
        (relax = 1) at zero coupling and the coupling ramp with the relaxed energy (a
        wrinkled zone grows from nothing; a homotopy in relax instead has no hoop stiffness
        near relax = 1 and fails for large zones), then, if fit, the mesh nodes onto the
        zone boundaries (fit_nodes)."""
        if self.relaxed:
            self.relax.value = 0.0
            self.cc.value = 0.0
            self._equilibrium0(Ptarget, dh)
            self.relax.value = 1.0
            self.solve_load(Ptarget)
            self._equilibrium_plain(Ptarget, dh, ramp_steps, start_done=True)
            self.check_relaxed()
            if fit:
                self.fit_nodes(lambda: self.solve_load(Ptarget))
                self.check_relaxed()
            return self.pole_height()
        return self._equilibrium_plain(Ptarget, dh, ramp_steps)

    def _equilibrium_plain(self, Ptarget, dh=0.05, ramp_steps=8, start_done=False):
        """Load-controlled equilibrium on the stable (first) branch at Ptarget.

        With a magnetic term the path is: trace the field-free membrane to Ptarget, then
        ramp the coupling from 0 to its value under load control (the flat start is
        compressive for some signs of the coupling, e.g. qu2024 with kappa > 0).
        start_done: the field-free state at Ptarget is already in w."""
        if self.magnet is not None and self.coupling != 0.0:
            self.cc.value = 0.0
            if not start_done:
                self._equilibrium0(Ptarget, dh)
            c_done, c_step = 0.0, self.coupling / ramp_steps
            while c_done != self.coupling:
                c_try = c_done + c_step
                if (c_try - self.coupling) * c_step > 0:
                    c_try = self.coupling
                w0 = self.w.x.array.copy()
                self.cc.value = c_try
                try:
                    self.solve_load(Ptarget)
                    c_done = c_try
                except SolveError:
                    self.w.x.array[:] = w0
                    c_step /= 2
                    if abs(c_step) < abs(self.coupling) * 1e-4:
                        raise
            return self.pole_height()
        if start_done:
            return self.pole_height()
        return self._equilibrium0(Ptarget, dh)

    def _equilibrium0(self, Ptarget, dh):
        def stop(hs, Ps):
            return Ps[-1] >= Ptarget or (len(Ps) > 2 and Ps[-1] < Ps[-2])
        hs, Ps, ws = self.trace(dh=dh, stop=stop)
        if Ps[-1] < Ptarget:
            raise SolveError(f"P={Ptarget} is above the limit pressure (max traced {max(Ps)})")
        i = len(Ps) - 1
        if i == 0:
            self.w.x.array[:] = ws[0]
        else:
            s = (Ptarget - Ps[i - 1]) / (Ps[i] - Ps[i - 1])
            self.w.x.array[:] = (1 - s) * ws[i - 1] + s * ws[i]
        self.w.x.scatter_forward()
        self.solve_load(Ptarget)
        return self.pole_height()

    def limit_point(self, dh=0.05, hs=None, Ps=None, ws=None, h_start=0.1):
        """Maximum of P(h) along the branch: (P_lim, h_lim, stretch_lim, rim angle data)."""
        if hs is None:
            hs, Ps, ws = self.trace(dh=dh, h_start=h_start,
                                    stop=lambda hs, Ps: len(Ps) > 2 and Ps[-1] < Ps[-2])
        else:
            hs, Ps, ws = list(hs), list(Ps), list(ws)
            h = hs[-1]
            while not (len(Ps) > 2 and Ps[-1] < Ps[-2]):
                h += dh
                self.w.x.array[:] = 2 * ws[-1] - ws[-2]
                Pg = 2 * Ps[-1] - Ps[-2]
                P = self.solve_height(h, Pg, Pg + 1e-4 * dh)
                hs.append(h), Ps.append(P), ws.append(self.w.x.array.copy())
        H = np.array(hs[-3:])
        Pv = np.array(Ps[-3:])
        cq = np.polyfit(H, Pv, 2)
        hc = -cq[1] / (2 * cq[0])
        bank_h, bank_w, bank_P = list(hs), list(ws), list(Ps)

        def P_at(h):
            j = int(np.argmin(np.abs(np.array(bank_h) - h)))
            self.w.x.array[:] = bank_w[j]
            P = self.solve_height(h, bank_P[j], bank_P[j] + 1e-7)
            bank_h.append(h), bank_w.append(self.w.x.array.copy()), bank_P.append(P)
            return P

        for delta in (dh / 4, dh / 40, dh / 400):
            hh = hc + delta * np.linspace(-1, 1, 5)
            pp = np.array([P_at(x) for x in hh])
            c4 = np.polyfit((hh - hc) / delta, pp, 4)
            d = np.polyder(c4)
            roots = [x.real for x in np.roots(d) if abs(x.imag) < 1e-12 and abs(x.real) < 1.5]
            if not roots:
                raise SolveError("limit point refinement failed")
            s = min(roots, key=abs)
            hc = hc + s * delta
        Plim = P_at(hc)
        return Plim, hc, self.pole_stretch()

    # ------------------------------------------------------------------ creep
    def creep(self, P, outputs, dt, fit=False):
        """RK4 in t at constant P; returns {t: (pole height, stretch, volume, wrinkled
        zones)} (an output t = 0 is the instantaneous equilibrium). fit: the t = 0 mesh
        nodes onto the zone boundaries (fit_nodes), then the mesh stays fixed. Relaxed:
        self.zone_track gets (t, zones) after every step."""
        self.equilibrium(P, fit=fit)
        xs = self.get_xi()
        t = 0.0
        res = {}
        outs = sorted(outputs)
        self.zone_track = [(0.0, self.wrinkled_zones())] if self.relaxed else []
        if outs and outs[0] == 0.0:
            res[0.0] = (self.pole_height(), self.pole_stretch(), self.volume(),
                        self.wrinkled_zones())
            outs = outs[1:]

        def rate(xstate):
            self.set_xi(xstate)
            self.solve_load(P)
            return self.xi_rates()

        def axpy(a, xs, ks):
            return [x + a * kk for x, kk in zip(xs, ks)]

        for to in outs:
            n = int(round((to - t) / dt))
            if n <= 0 or abs(n * dt - (to - t)) > 1e-9 * max(1.0, to):
                raise ValueError(f"dt={dt} does not divide output interval to {to}")
            for _ in range(n):
                k1 = rate(xs)
                k2 = rate(axpy(dt / 2, xs, k1))
                k3 = rate(axpy(dt / 2, xs, k2))
                k4 = rate(axpy(dt, xs, k3))
                xs = [x + dt / 6 * (a + 2 * b + 2 * c + d)
                      for x, a, b, c, d in zip(xs, k1, k2, k3, k4)]
                if self.relaxed:
                    self.set_xi(xs)
                    self.solve_load(P)
                    self.zone_track.append((t + (_ + 1) * dt, self.wrinkled_zones()))
            t = to
            self.set_xi(xs)
            self.solve_load(P)
            res[to] = (self.pole_height(), self.pole_stretch(), self.volume(),
                       self.wrinkled_zones())
        return res

    # ------------------------------------------------------- instability time
    def _Peq(self, xs, h, Pg):
        self.set_xi(xs)
        return self.solve_height(h, Pg, Pg * (1 + 1e-9))

    def _dtdh(self, t, xs, h, P, eps_h=1e-3, eps_t=1e-3):
        """(dt/dh, dxi/dt) at (xi, h) on the constant-P creep path."""
        w_base = None
        self._Peq(xs, h, P)
        w_base = self.w.x.array.copy()
        self.set_xi(xs)
        f = self.xi_rates()

        def Ph(hh):
            self.w.x.array[:] = w_base
            return self._Peq(xs, hh, P)

        def Pxi(e):
            self.w.x.array[:] = w_base
            return self._Peq([x + e * ff for x, ff in zip(xs, f)], h, P)

        dPdh = _fd(Ph, h, eps_h)
        dPdt = _fd(Pxi, 0.0, eps_t)
        self.w.x.array[:] = w_base
        self.set_xi(xs)
        return -dPdh / dPdt, f

    def _dtdh_exact(self, t, xs, h, P):
        """(dt/dh, xi_dot) from the linearized displacement-controlled problem.

        With the full Jacobian J (no BCs), e = pole-z unit vector and c = dF/dxi[xi_dot]:
        y_h solves J_D y_h = -J e, y_c solves J_D y_c = -c (J_D: J with the rim and pole
        rows/columns of the displacement-controlled problem replaced by identity, zero
        right-hand side there).  The pole row gives
            dP/dh = -(J (e + y_h))_p / D,   dP/dxi[xi_dot] = -((J y_c)_p + c_p) / D,
        (D the common pressure coefficient), so dt/dh = -(J (e + y_h))_p / ((J y_c)_p + c_p).
        """
        from petsc4py import PETSc
        import dolfinx.fem.petsc as fp
        self._Peq(xs, h, P)
        self.set_xi(xs)
        f = self.xi_rates()
        for dt_, ff in zip(self.dxi, f):
            for d, fi in zip(dt_, ff):
                d.x.array[:] = fi
        Jf = fp.assemble_matrix(self.J_form)
        Jf.assemble()
        JD = fp.assemble_matrix(self.J_form, bcs=self.bcs_disp)
        JD.assemble()
        if self._ksp is None:
            self._ksp = PETSc.KSP().create(MPI.COMM_SELF)
            self._ksp.setType("preonly")
            self._ksp.getPC().setType("lu")
        self._ksp.setOperators(JD)
        e = Jf.createVecRight()
        e.set(0.0)
        e.setValue(self.dof_z0, 1.0)
        e.assemble()
        Je = Jf.createVecLeft()
        Jf.mult(e, Je)
        rhs_h = Je.copy()
        rhs_h.scale(-1.0)
        c = fp.assemble_vector(self.dF_xi_form)
        c.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        rhs_c = c.copy()
        rhs_c.scale(-1.0)
        for v in (rhs_h, rhs_c):
            v.setValues(self.bc_dofs.astype(np.int32), np.zeros(len(self.bc_dofs)))
            v.assemble()
        yh, yc = Jf.createVecRight(), Jf.createVecRight()
        self._ksp.solve(rhs_h, yh)
        self._ksp.solve(rhs_c, yc)
        if self._ksp.getConvergedReason() < 0:
            raise SolveError("linear solve for the creep-path tangent failed")
        yh.axpy(1.0, e)
        t1, t2 = Jf.createVecLeft(), Jf.createVecLeft()
        Jf.mult(yh, t1)
        Jf.mult(yc, t2)
        Nh = t1.getValue(self.dof_z0)
        Nc = t2.getValue(self.dof_z0) + c.getValue(self.dof_z0)
        for o in (Jf, JD, e, Je, rhs_h, rhs_c, c, yh, yc, t1, t2):
            o.destroy()
        return -Nh / Nc, f

    def _rhs_s(self, y, P, alpha):
        """d/ds of (t, h, xi) along the arclength s of the curve (t, alpha h)."""
        t, h, xs = y
        if self.tangent == "exact":
            g, f = self._dtdh_exact(t, xs, h, P)
        else:
            g, f = self._dtdh(t, xs, h, P)
        nrm = math.sqrt(g * g + alpha * alpha)
        dts, dhs = g / nrm, 1.0 / nrm
        return (dts, dhs, [dts * ff for ff in f]), g

    def _rk4_s(self, y, ds, P, alpha, first=None):
        def add(y, a, k):
            return (y[0] + a * k[0], y[1] + a * k[1], [x + a * kk for x, kk in zip(y[2], k[2])])
        k1 = first if first is not None else self._rhs_s(y, P, alpha)[0]
        k2 = self._rhs_s(add(y, ds / 2, k1), P, alpha)[0]
        k3 = self._rhs_s(add(y, ds / 2, k2), P, alpha)[0]
        k4 = self._rhs_s(add(y, ds, k3), P, alpha)[0]
        return (y[0] + ds / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                y[1] + ds / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
                [x + ds / 6 * (a + 2 * b + 2 * c + d)
                 for x, a, b, c, d in zip(y[2], k1[2], k2[2], k3[2], k4[2])])

    def instability_time(self, P, ds, alpha=10.0, max_steps=5000):
        """t_c at constant P: maximum of t along the creep path (see module doc).

        The path (t, h, xi) is integrated by RK4 in the arclength s of (t, alpha*h), which
        is smooth through the fold; t_c is where dt/dh = 0, located by a secant on the
        length of the last step."""
        if self.relaxed:
            raise ValueError("instability time: not implemented for relaxed wrinkling")
        h0 = self.equilibrium(P)
        y = (0.0, h0, self.get_xi())
        k, g = self._rhs_s(y, P, alpha)
        if g <= 0:
            raise SolveError("dt/dh <= 0 at t=0: P above the instantaneous limit pressure")
        steps = 0
        while True:
            yn = self._rk4_s(y, ds, P, alpha, first=k)
            kn, gn = self._rhs_s(yn, P, alpha)
            steps += 1
            if gn <= 0:
                break
            y, k, g = yn, kn, gn
            if steps > max_steps:
                raise SolveError(f"no instability found within {max_steps} steps")
        s0, g0, s1, g1 = 0.0, g, ds, gn
        for _ in range(40):
            sn = s1 - g1 * (s1 - s0) / (g1 - g0)
            ys = self._rk4_s(y, sn, P, alpha, first=k)
            _, gs = self._rhs_s(ys, P, alpha)
            s0, g0, s1, g1 = s1, g1, sn, gs
            if abs(s1 - s0) < 1e-12 * ds or gs == 0.0:
                break
        else:
            raise SolveError("secant for the instability point did not converge")
        tc, hc = ys[0], ys[1]
        self._Peq(ys[2], hc, P)
        return tc, hc, steps, self.pole_stretch()
