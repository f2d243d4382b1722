"""Thin axisymmetric incompressible neo-Hookean solid: the 3D check of membrane theory.

Reference domain (R, Z) in [0, 1] x [0, H] (lengths / R0, G = 1).  Unknowns: displacement
(u_r, u_z) in P2 and pressure p in P1 (Taylor-Hood) on triangles.  r = R + u_r, z = Z + u_z,

    F = [[r_R, r_Z, 0], [z_R, z_Z, 0], [0, 0, r/R]],   J = det F,
    W = 1/2 (tr F^T F - 3) - p (J - 1) + W_mag,
    W_mag = kappa/2 |F N3|^2                          (qu2024, N3 = e_Z)
          | -m (F N3).e_z = -m z_Z                     (zhao2019)
          | -m (R_pol N3).e_z = -m (r_R + z_Z)/sqrt((r_R + z_Z)^2 + (z_R - r_Z)^2)
                                                       (yan2023: rotation of the polar
                                                        decomposition of the meridional
                                                        2x2 block; the hoop stretch is a
                                                        pure stretch along e_theta)
    Pi = int W R dR dZ + (P_s / 2) int_{Z=0} r^2 z_R dR    (follower pressure P_s on the
                                                           bottom face, pushing toward +z;
                                                           minus P_s times the volume).
P_s = P H: the membrane pressure is P = p R0 / (G H).  BCs: u_r = 0 on the axis; clamped
rim after the uniform pre-stretch: r = k, z = H/2 + (Z - H/2)/k^2 at R = 1 (k = 1: u = 0).  The initial guess is the membrane
solution (shifted so its mid-surface is the membrane surface) and Newton (SNES, MUMPS LU)
solves directly at the target pressure; if that fails it steps the pressure up.
Reported: mid-surface pole height u_z(0, H/2) against the membrane pole height z(0).
"""

from __future__ import annotations

import json
import math
import time

import numpy as np

from common import SNES_OPTIONS, SolveError, jit_options
from mpi4py import MPI

import basix.ufl
import ufl
from dolfinx import fem
from dolfinx import mesh as dmesh
from dolfinx.fem.petsc import NonlinearProblem

_counter = [0]


class ThinSolid:
    def __init__(self, H, nR=160, nZ=4, rim_grading=0.1, z_grading=False, k=1.0, magnet=None,
                 coupling=0.0, branches=()):
        t0 = time.perf_counter()
        _counter[0] += 1
        self.H, self.k = H, k
        msh = dmesh.create_rectangle(MPI.COMM_SELF, [np.array([0.0, 0.0]), np.array([1.0, 1.0])],
                                     [nR, nZ], dmesh.CellType.triangle,
                                     diagonal=dmesh.DiagonalType.crossed)
        x = msh.geometry.x
        xi = x[:, 0].copy()
        a = rim_grading   # dR/dxi = a at the rim, 2 - a at the axis
        x[:, 0] = 1.0 - (1.0 - xi) * (a + (1.0 - a) * (1.0 - xi))
        # Chebyshev-like clustering toward both faces (the clamped rim meets the free faces
        # in corner singularities); a node stays at the mid-surface Z = H/2 for even nZ
        x[:, 1] = H * (0.5 - 0.5 * np.cos(np.pi * x[:, 1])) if z_grading else H * x[:, 1]
        self.msh = msh
        self.ncells = msh.topology.index_map(2).size_local
        P2 = basix.ufl.element("Lagrange", "triangle", 2, shape=(2,))
        P1 = basix.ufl.element("Lagrange", "triangle", 1)
        self.W = fem.functionspace(msh, basix.ufl.mixed_element([P2, P1]))
        self.w = fem.Function(self.W)
        uu, p = ufl.split(self.w)
        X = ufl.SpatialCoordinate(msh)
        Rr = X[0]
        r = Rr + uu[0]
        z = X[1] + uu[1]
        g = ufl.grad(ufl.as_vector([r, z]))
        rR, rZ, zR, zZ = g[0, 0], g[0, 1], g[1, 0], g[1, 1]
        lt = r / Rr
        I1 = rR**2 + rZ**2 + zR**2 + zZ**2 + lt**2
        J = (rR * zZ - rZ * zR) * lt
        self.branches = [(float(f), float(tau)) for f, tau in branches]
        md = {"quadrature_degree": 6}
        if not self.branches:
            Wd = 0.5 * (I1 - 3) - p * (J - 1)
        else:
            # Maxwell branches: Cv (viscous right Cauchy-Green tensor, axisymmetric: RR, ZZ,
            # Theta-Theta, RZ) at the quadrature points; branch energy gb/2 (tr(C Cv^-1) - 3),
            # law dCv/dt = (C - tr(C Cv^-1)/3 Cv)/tau (integrated by RK4 in `creep`)
            md = {"quadrature_degree": 6, "quadrature_scheme": "default"}
            self.Q = fem.functionspace(msh, basix.ufl.quadrature_element(
                "triangle", value_shape=(), scheme="default", degree=6))
            CRR = rR**2 + zR**2
            CZZ = rZ**2 + zZ**2
            CRZ = rR * rZ + zR * zZ
            CTT = lt**2
            ga = 1.0 - sum(f for f, _ in self.branches)
            Wd = ga / 2 * (I1 - 3) - p * (J - 1)
            self.cv = []
            for f, _ in self.branches:
                cv = [fem.Function(self.Q) for _ in range(4)]   # RR, ZZ, TT, RZ
                for q, v in zip(cv, (1.0, 1.0, 1.0, 0.0)):
                    q.x.array[:] = v
                a_, b_, d_, c_ = cv
                tr_ = (CRR * b_ - 2 * CRZ * c_ + CZZ * a_) / (a_ * b_ - c_**2) + CTT / d_
                Wd += f / 2 * (tr_ - 3)
                self.cv.append(cv)
            from basix import make_quadrature, CellType
            pts, _ = make_quadrature(CellType.triangle, 6)
            self.nq = pts.shape[0]
            self.C_expr = fem.Expression(ufl.as_vector([CRR, CZZ, CTT, CRZ]), pts,
                                         jit_options=jit_options())
            self.qdofs = self.Q.dofmap.list[np.arange(self.ncells, dtype=np.int32)]
        c = float(coupling)
        if magnet == "qu2024":
            Wd += 0.5 * c * (rZ**2 + zZ**2)
        elif magnet in ("zhao2019", "zhao2019_shear_relaxed"):
            Wd += -c * zZ
        elif magnet in ("yan2023", "yan2023_shear_relaxed"):
            Wd += -c * (rR + zZ) / ufl.sqrt((rR + zZ)**2 + (zR - rZ)**2)
        elif magnet is not None:
            raise ValueError(magnet)
        self.Ps = fem.Constant(msh, 0.0)
        fdim = 1
        bottom = dmesh.locate_entities_boundary(msh, fdim, lambda x: np.isclose(x[1], 0.0))
        ft = dmesh.meshtags(msh, fdim, np.sort(bottom), np.full(len(bottom), 1, dtype=np.int32))
        dx = ufl.Measure("dx", domain=msh, metadata=md)
        ds = ufl.Measure("ds", domain=msh, subdomain_data=ft, metadata=md)
        Pi = Wd * Rr * dx + 0.5 * self.Ps * r**2 * zR * ds(1)
        Fres = ufl.derivative(Pi, self.w, ufl.TestFunction(self.W))
        Jac = ufl.derivative(Fres, self.w, ufl.TrialFunction(self.W))
        Vu = self.W.sub(0)
        axis = dmesh.locate_entities_boundary(msh, fdim, lambda x: np.isclose(x[0], 0.0))
        rim = dmesh.locate_entities_boundary(msh, fdim, lambda x: np.isclose(x[0], 1.0))
        zero = fem.Constant(msh, 0.0)
        # clamped rim after the uniform pre-stretch k: r = k, thickness H/k^2 about the
        # fixed mid-surface point z = H/2
        Vuz, _ = Vu.sub(1).collapse()
        self.rim_uz = fem.Function(Vuz)
        self.rim_uz.interpolate(lambda x: (x[1] - H / 2) * (1.0 / k**2 - 1.0))
        bcs = [fem.dirichletbc(zero, fem.locate_dofs_topological(Vu.sub(0), fdim, axis), Vu.sub(0)),
               fem.dirichletbc(fem.Constant(msh, k - 1.0),
                               fem.locate_dofs_topological(Vu.sub(0), fdim, rim), Vu.sub(0)),
               fem.dirichletbc(self.rim_uz,
                               fem.locate_dofs_topological((Vu.sub(1), Vuz), fdim, rim),
                               Vu.sub(1))]
        opts = dict(SNES_OPTIONS)
        opts.update({"pc_factor_mat_solver_type": "mumps", "snes_linesearch_type": "bt",
                     "snes_atol": 1e-11, "snes_rtol": 1e-11, "snes_stol": 1e-11,
                     "snes_max_it": 50})
        self.problem = NonlinearProblem(Fres, self.w, bcs=bcs, J=Jac,
                                        petsc_options_prefix=f"solid{_counter[0]}_",
                                        petsc_options=opts, jit_options=jit_options())
        # dofs: u_z at (0, H/2)
        Vz, mz = self.W.sub(0).sub(1).collapse()
        cz = Vz.tabulate_dof_coordinates()
        i = int(np.argmin(np.abs(cz[:, 0]) + np.abs(cz[:, 1] - H / 2)))
        if abs(cz[i, 0]) > 1e-14 or abs(cz[i, 1] - H / 2) > 1e-12 * max(H, 1):
            raise RuntimeError("no dof at the mid-surface pole")
        self.dof_pole_mid = int(np.asarray(mz).ravel()[i])
        self.ndofs = self.W.dofmap.index_map.size_local * self.W.dofmap.index_map_bs
        self.compile_seconds = time.perf_counter() - t0
        self.newton_its = 0

    def set_guess(self, Rm, rm, zm, pm, layer=5.0):
        """Initial guess from a membrane solution sampled at increasing Rm: every fibre
        along the membrane normal with the membrane thickness stretch (Kirchhoff-Love
        kinematics), turned back to vertical and unstretched within `layer`*H of the
        clamped rim."""
        H = self.H
        drm, dzm = np.gradient(rm, Rm), np.gradient(zm, Rm)
        l1 = np.sqrt(drm**2 + dzm**2)
        l2 = np.where(Rm > 0, rm / np.where(Rm > 0, Rm, 1.0), drm)
        l3 = 1.0 / (l1 * l2)
        nr, nz = -dzm / l1, drm / l1

        def fun(x):
            R, Z = x[0], x[1]
            b = np.clip((1.0 - R) / (layer * H), 0.0, 1.0)
            b = b * b * (3 - 2 * b)          # smooth blend: 0 at the rim, 1 inside
            off = Z - H / 2
            onr = b * np.interp(R, Rm, l3 * nr)
            onz = b * np.interp(R, Rm, l3 * nz) + (1 - b) / self.k**2
            r = np.interp(R, Rm, rm) + off * onr
            z = np.interp(R, Rm, zm) + H / 2 + off * onz
            return np.vstack([r - R, z - Z])

        Vc, m = self.W.sub(0).collapse()
        f = fem.Function(Vc)
        f.interpolate(fun)
        self.w.x.array[np.asarray(m).ravel()] = f.x.array
        Vp, mp = self.W.sub(1).collapse()
        g = fem.Function(Vp)
        g.interpolate(lambda x: np.interp(x[0], Rm, l3**2))
        self.w.x.array[np.asarray(mp).ravel()] = g.x.array
        self.w.x.scatter_forward()

    def solve(self, P):
        self.Ps.value = P * self.H
        self.problem.solve()
        reason = self.problem.solver.getConvergedReason()
        self.newton_its += self.problem.solver.getIterationNumber()
        if reason <= 0:
            raise SolveError(f"solid SNES failed at P={P}, H={self.H}: reason {reason}")
        self.w.x.scatter_forward()

    def mid_pole_height(self):
        return float(self.w.x.array[self.dof_pole_mid])

    def _C_q(self):
        cells = np.arange(self.ncells, dtype=np.int32)
        a = self.C_expr.eval(self.msh, cells).reshape(self.ncells, self.nq, 4)
        out = np.empty((4, self.Q.dofmap.index_map.size_local))
        for j in range(4):
            out[j, self.qdofs.ravel()] = a[:, :, j].ravel()
        return out

    def _rates(self):
        C = self._C_q()
        out = []
        for (f, tau), cv in zip(self.branches, self.cv):
            a, b, d, c = (q.x.array for q in cv)
            I1e = (C[0] * b - 2 * C[3] * c + C[1] * a) / (a * b - c * c) + C[2] / d
            out.append(np.array([(C[j] - I1e / 3 * q.x.array) / tau
                                 for j, q in enumerate(cv)]))
        return out

    def _set_cv(self, xs):
        for cv, x in zip(self.cv, xs):
            for q, v in zip(cv, x):
                q.x.array[:] = v

    def creep(self, P, t_end, dt, max_halvings=6):
        """Classic RK4 in t on Cv at constant P (equilibrium solve at every stage); the
        state at t = 0 (Cv = I) must have been solved.  A step whose stage solve fails is
        redone as two half steps (recursively, up to max_halvings); self.halved counts them."""
        n = int(round(t_end / dt))
        self.halved = 0

        def rate(x):
            self._set_cv(x)
            self.solve(P)
            return self._rates()

        def axpy(a, x, k):
            return [xx + a * kk for xx, kk in zip(x, k)]

        def step(xs, h, level):
            w0 = self.w.x.array.copy()
            try:
                self._set_cv(xs)
                k1 = self._rates()
                k2 = rate(axpy(h / 2, xs, k1))
                k3 = rate(axpy(h / 2, xs, k2))
                k4 = rate(axpy(h, xs, k3))
                xn = [x + h / 6 * (a + 2 * b + 2 * c + d)
                      for x, a, b, c, d in zip(xs, k1, k2, k3, k4)]
                self._set_cv(xn)
                self.solve(P)
                return xn
            except SolveError:
                if level >= max_halvings:
                    raise
                self.w.x.array[:] = w0
                self.halved += 1
                return step(step(xs, h / 2, level + 1), h / 2, level + 1)

        xs = [np.array([q.x.array.copy() for q in cv]) for cv in self.cv]
        for _ in range(n):
            xs = step(xs, dt, 0)
        return self.mid_pole_height()


def membrane_guess(P, ne=64, degree=4, magnet=None, coupling=0.0, k=1.0, fibre="normal"):
    import membrane as M
    m = M.Membrane(ne, degree=degree, magnet=magnet, coupling=coupling, k=k, fibre=fibre)
    h = m.equilibrium(P)
    Xu = m.Xz
    order = np.argsort(Xu)
    R = Xu[order]
    u = m.w.x.array[m.mu][order]
    z = m.w.x.array[m.mz][order]
    r = R * u
    # lambda3^2 ~ through-thickness: p = lambda3^2 makes sigma_33 = 0 (use 1/u^4 as guess)
    p = 1.0 / u**4
    return h, R, r, z, p


def membrane_creep(P, t, dt, branches, ne=64, degree=4, magnet=None, coupling=0.0, k=1.0,
                   fibre="normal"):
    import membrane as M
    m = M.Membrane(ne, degree=degree, magnet=magnet, coupling=coupling, k=k, fibre=fibre,
                   branches=branches)
    return m.creep(P, [t], dt)[t][0]


def _ratios(d):
    return [d[i] / d[i + 1] if d[i] is not None and d[i + 1] is not None else None
            for i in range(len(d) - 1)]


def run_thin_solid(cfg, scenes_dir, disc, out_dir):
    import run as _run
    t0 = time.perf_counter()
    res = {"description": "thin axisymmetric incompressible neo-Hookean solid (Taylor-Hood "
                          "P2-P1, 3D magnetic energies) vs membrane, k = 1; mid-surface pole "
                          "height u_z(0, H/2) against the membrane pole height z(0); "
                          "difference = solid - membrane. membrane_pole_height is the scene's "
                          "membrane model (zhao2019/yan2023: magnet.fibre, default free); "
                          "*_normal: the normal-fibre forms (the non-converging reference); "
                          "creep: one Maxwell branch added to the scene (3D law "
                          "dCv/dt = (C - tr(C Cv^-1)/3 Cv)/tau in the solid), solid and "
                          "membrane both by RK4 with the same dt (difference), and the "
                          "membrane at a fine dt for reference",
           "thicknesses": cfg["thicknesses"], "cases": {}}
    nR_list = cfg.get("nR", [120, 240])
    nZ_list = cfg.get("nZ", [2, 4])
    grading = cfg.get("rim_grading", 0.1)
    ccfg = cfg.get("creep")
    ne_m, deg_m = disc["levels"]["static"][-1]["mesh"], disc["degree"]
    comp = 0.0
    summary = {}
    for scene in cfg["scenes"]:
        sc = _run.load_scene(scenes_dir / f"{scene}.json")
        P = sc["P"]
        if sc["branches"]:
            raise ValueError("thin solid reference scenes must be hyperelastic")
        mkw = dict(magnet=sc["magnet"], coupling=sc["coupling"], k=sc["k"])
        hm, Rm, rm, zm, pm = membrane_guess(P, ne=ne_m, degree=deg_m, fibre=sc["fibre"], **mkw)
        entry = {"scene": scene, "pressure": P, "prestretch": sc["k"], "magnet": sc["magnet"],
                 "coupling": sc["coupling"], "membrane_pole_height": hm, "solid": []}
        shear = sc["magnet"] in ("zhao2019", "yan2023")
        if sc["magnet"] is not None:
            entry["fibre"] = sc["fibre"]
        hx = hn = None
        if shear:
            # diagnostic membrane with the closed-form transverse-shear relaxation
            hx = membrane_guess(P, ne=ne_m, degree=deg_m, fibre="normal",
                                **{**mkw, "magnet": sc["magnet"] + "_shear_relaxed"})[0]
            entry["membrane_pole_height_shear_relaxed"] = hx
            hn = membrane_guess(P, ne=ne_m, degree=deg_m, fibre="normal", **mkw)[0] \
                if sc["fibre"] != "normal" else hm
            entry["membrane_pole_height_normal"] = hn
        diffs, diffs_x, diffs_n = [], [], []
        for H in cfg["thicknesses"]:
            vals = []
            for nR, nZ in zip(nR_list, nZ_list):
                s = ThinSolid(H, nR=nR, nZ=nZ, rim_grading=grading, **mkw)
                comp += s.compile_seconds
                s.set_guess(Rm, rm, zm, pm)
                ts = time.perf_counter()
                s.solve(P)
                vals.append((s.mid_pole_height(), time.perf_counter() - ts, s.ndofs,
                             s.newton_its))
            hs = vals[-1][0]
            d = hs - hm
            diffs.append(d)
            entry["solid"].append({
                "thickness": H, "mid_pole_height": hs,
                "refinement_change": hs - vals[0][0],
                "mesh": {"nR": nR_list[-1], "nZ": nZ_list[-1], "rim_grading": grading,
                         "dofs": vals[-1][2]},
                "coarse_mesh": {"nR": nR_list[0], "nZ": nZ_list[0], "dofs": vals[0][2]},
                "newton_iterations": vals[-1][3], "solve_seconds": round(vals[-1][1], 3),
                "difference": d, "difference_over_H": d / H})
            if hx is not None:
                diffs_x.append(hs - hx)
                entry["solid"][-1]["difference_to_shear_relaxed"] = hs - hx
                diffs_n.append(hs - hn)
                entry["solid"][-1]["difference_to_normal"] = hs - hn
        entry["difference_ratios"] = ratios = _ratios(diffs)
        summary[scene] = {"differences": diffs, "ratios": ratios}
        if hx is not None:
            entry["difference_to_shear_relaxed_ratios"] = _ratios(diffs_x)
            entry["difference_to_normal_ratios"] = _ratios(diffs_n)
            summary[scene]["differences_to_shear_relaxed"] = diffs_x
            summary[scene]["ratios_shear_relaxed"] = entry["difference_to_shear_relaxed_ratios"]
            summary[scene]["differences_to_normal"] = diffs_n
            summary[scene]["ratios_normal"] = entry["difference_to_normal_ratios"]
        if ccfg is not None and scene in ccfg["scenes"]:
            entry["creep"] = _thin_creep(ccfg, sc, P, mkw, ne_m, deg_m, grading,
                                         (Rm, rm, zm, pm), shear, cfg["thicknesses"])
            comp += entry["creep"].pop("_compile")
            summary[scene]["creep"] = {
                k: entry["creep"][k] for k in ("time", "differences", "ratios",
                                               "differences_to_normal", "ratios_normal")
                if k in entry["creep"]}
        res["cases"][scene] = entry
        print(f"  thin solid {scene}: {json.dumps(summary[scene])} "
              f"[{time.perf_counter() - t0:.0f} s]", flush=True)
    res["summary"] = summary
    total = time.perf_counter() - t0
    res["solve_seconds"] = round(total - comp, 3)
    res["compile_seconds"] = round(comp, 3)
    with open(out_dir / "thin_solid.json", "w") as f:
        json.dump(res, f, indent=2)
        f.write("\n")
    return res


def _thin_creep(ccfg, sc, P, mkw, ne_m, deg_m, grading, guess, shear, thicknesses):
    """Solid vs membrane at time ccfg['time'] with the branches ccfg['branches']."""
    br = [tuple(b) for b in ccfg["branches"]]
    T, dt, dt_ref = float(ccfg["time"]), float(ccfg["dt"]), float(ccfg.get("dt_reference", 0.025))
    out = {"time": T, "branches": [list(b) for b in br], "dt": dt, "dt_reference": dt_ref}
    hm = membrane_creep(P, T, dt, br, ne=ne_m, degree=deg_m, fibre=sc["fibre"], **mkw)
    out["membrane_pole_height"] = hm
    out["membrane_pole_height_dt_reference"] = membrane_creep(
        P, T, dt_ref, br, ne=ne_m, degree=deg_m, fibre=sc["fibre"], **mkw)
    hn = None
    if shear:
        hn = membrane_creep(P, T, dt, br, ne=ne_m, degree=deg_m, fibre="normal", **mkw)
        out["membrane_pole_height_normal"] = hn
    nR_list, nZ_list = ccfg["nR"], ccfg["nZ"]
    grading = ccfg.get("rim_grading", grading)
    out["solid"], diffs, diffs_n, comp = [], [], [], 0.0
    for H in thicknesses:
        vals, failed = [], None
        for nR, nZ in zip(nR_list, nZ_list):
            s = ThinSolid(H, nR=nR, nZ=nZ, rim_grading=grading, branches=br, **mkw)
            comp += s.compile_seconds
            s.set_guess(*guess)
            ts = time.perf_counter()
            s.solve(P)
            h0 = s.mid_pole_height()
            try:
                hT = s.creep(P, T, dt)
            except SolveError as e:
                # recorded, not fatal: the clamp-corner elements (see the README)
                failed = f"{nR} x {nZ}: {e}"
                print(f"  thin solid creep H={H}: {failed}", flush=True)
                break
            vals.append((hT, h0, time.perf_counter() - ts, s.newton_its, s.halved))
        if failed is not None:
            out["solid"].append({"thickness": H, "failed": failed,
                                 **({"coarse_mid_pole_height": vals[0][0],
                                     "coarse_difference": vals[0][0] - hm} if vals else {})})
            diffs.append(None)
            if hn is not None:
                diffs_n.append(None)
            continue
        hs = vals[-1][0]
        e = {"thickness": H, "mid_pole_height": hs, "refinement_change": hs - vals[0][0],
             "mid_pole_height_t0": vals[-1][1],
             "mesh": {"nR": nR_list[-1], "nZ": nZ_list[-1], "rim_grading": grading},
             "coarse_mesh": {"nR": nR_list[0], "nZ": nZ_list[0]},
             "newton_iterations": vals[-1][3], "solve_seconds": round(vals[-1][2], 3),
             "halved_steps": [v[4] for v in vals],
             "difference": hs - hm, "difference_over_H": (hs - hm) / H}
        diffs.append(hs - hm)
        if hn is not None:
            e["difference_to_normal"] = hs - hn
            diffs_n.append(hs - hn)
        out["solid"].append(e)
    out["differences"], out["ratios"] = diffs, _ratios(diffs)
    if hn is not None:
        out["differences_to_normal"], out["ratios_normal"] = diffs_n, _ratios(diffs_n)
    out["_compile"] = comp
    return out
