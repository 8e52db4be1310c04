#!/usr/bin/env python3
"""The demo tune (examples/tune_vertical_cpid.toml) written again, independently, in Python.

What a new user of SciPy would write to tune the thesis's vertical cascade PID (5.1.1, Fig. 5.3) on
the field rig's tripping scenario: the closed loop compiled with Numba, driven by
scipy.optimize.least_squares (method "trf", bounds, 2-point finite differences). It is the SciPy
half of the side-by-side benchmark of issue 12; compare_with_scipy.py runs it against derrick.

The closed loop, as derrick's tune job defines it:
  plant       hoist: actuator (3.1) -> gearbox (3.2) -> drum with cable layers (3.4)-(3.8) -> hook
              (3.5), (3.13), (3.18)-(3.19); state [tau_A, dtau_A/dt, x, v], RK4 at dt with the inputs
              held over each step;
  controller  CPID (5.1.1) in hook-force units: outer PID on the speed error, inner PID on the
              hoisting acceleration (the backward difference of v), each P + I/s + D.N.s/(s + N)
              with a forward-Euler integral and a backward-Euler derivative filter, clamping
              anti-windup; its newtons become motor torque by r(x=0)/(n.RG); plus the static
              holding torque (3.19) at the current hook position as feedforward; run every
              sample_time with a zero-order hold;
  residuals   r_k = sqrt(h).(ref_k - v_k) at every controller sample, so sum r^2 is the sampled
              ISE (5.66)-(5.67).

Before it optimises, it evaluates its residuals at the initial gains and compares them with
derrick's (written by build/release/benchmarks/demo_residuals): the comparison is meaningless
unless both codes solve the same problem, so it stops (exit 3) when max|dr|/max|r| > 1e-12.

  python3 tune_vertical_cpid_scipy.py --derrick-residuals DIR [--job JOB.toml] [--threads 1|2]
                                      [--json OUT.json] [--check-only] [--verify-jacobian]

--threads 1: jac="2-point" (SciPy's own finite differences, one simulation after another).
--threads 2: a callable jac with the same step rule as "2-point", its columns simulated on two
             threads (the Numba kernel releases the GIL).
Exit codes: 0 done (or "skipped: ..." when SciPy or Numba is missing), 2 bad input,
3 residuals differ from derrick's.
"""

import argparse
import json
import math
import os
import sys
import time

T_START = time.perf_counter()


def _limit_blas_threads():
    # The route's thread count must be the whole story: OpenBLAS would otherwise run SciPy's SVD on
    # every core. Set before NumPy is imported, and only where the caller has not chosen.
    threads = "1"
    for i, a in enumerate(sys.argv):
        if a == "--threads" and i + 1 < len(sys.argv):
            threads = sys.argv[i + 1]
        elif a.startswith("--threads="):
            threads = a.split("=", 1)[1]
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, threads)


_limit_blas_threads()

try:
    import numpy as np
    import numba
    import scipy
    from scipy.optimize import least_squares
except ImportError as e:  # pragma: no cover - depends on the machine
    print(f"skipped: {e.name or e} is not installed (apt-get install python3-scipy python3-numba)")
    sys.exit(0)

import tomllib
from concurrent.futures import ThreadPoolExecutor

T_IMPORTED = time.perf_counter()

# ---------------------------------------------------------------------------------------------
# The field rig (thesis Appendix A, Simulink column), SI. Only what the hoist uses.
FIELD_RIG = dict(
    g=9.81,                # m/s^2
    rg=10.0,               # gearbox ratio RG (3.2)
    lines=6.0,             # n, cable lines through the sheaves
    r1=0.381,              # R1, bare drum radius, m (3.4)
    r2=0.32,               # R2, radius in the drum inertia, m (3.8)
    m_disk=200.0,          # each drum disc, kg (3.8)
    r_disk=1.2,            # m
    m_cable0=1000.0,       # hanging cable at x = 0, kg (3.6)
    m_cyl0=500.0,          # cable on the drum at x = 0, kg (3.7)
    r_cable=0.01,          # rc, m (3.4)
    m_cable_per_m=1.0,     # kg/m (3.6)
    m_top=50000.0,         # mT, top drive + hook, kg (3.5)
    rows=20.0,             # i, turns per layer (3.4)
    layers=10,             # j, layers wound at x = 0 (3.4)
    hook_density=7500.0,   # HD, kg/m^3 (3.13)
    pipe_mass=1000.0,      # MP, kg
    mud_density=1400.0,    # MD, kg/m^3 (3.13)
    mud_friction=20.0,     # Kf, N.s/m (3.14), (3.19)
    actuator_wn=200.0,     # rad/s (3.1); the thesis gives none, the demo overrides it
    actuator_zeta=1.0,
    drawworks_torque_max=1e5,  # N.m
)

# Appendix B, CPID: (name, initial, lower, upper, scale), in the gain order of the controller.
APPENDIX_B_CPID = [
    ("po", -667795.0, -667800.0, -667700.0, 2.0),
    ("io", -85473222.0, -85473300.0, -85473200.0, 2.0),
    ("do", -1074.0, -1100.0, -1050.0, 1.0),
    ("no", 2845.0, 2800.0, 2900.0, 2.0),
    ("pi", 107.0, 100.0, 150.0, 1.0),
    ("ii", 641860.0, 641800.0, 641900.0, 2.0),
    ("di", -0.0014, -0.1, -0.001, 0.01),
    ("ni", 23788.0, 23700.0, 23800.0, 2.0),
]
GAIN_NAMES = [row[0] for row in APPENDIX_B_CPID]

# derrick's LeastSquaresOptions defaults, which the demo job does not change.
DERRICK_DEFAULT_TOLERANCES = dict(function_tolerance=1e-6, gradient_tolerance=1e-10, parameter_tolerance=1e-6)

# A state above this is a diverged loop (derrick's tuning loop uses the same guard).
STATE_BOUND = 1e9

# Units this reader accepts, to SI: a scale (no offsets are needed here).
UNITS = {"m": 1.0, "ft": 0.3048, "m/s": 1.0, "ft/min": 0.3048 / 60.0, "N": 1.0, "rad/s": 1.0}


class JobError(Exception):
    pass


def _quantity(value, si_unit, where):
    """A job-file number (SI) or "value unit" string, to SI."""
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        parts = value.split(None, 1)
        number, unit = float(parts[0]), (parts[1].strip() if len(parts) > 1 else si_unit)
        return _to_si(number, unit, si_unit, where)
    raise JobError(f"{where}: expected a number or a \"value unit\" string")


def _to_si(number, unit, si_unit, where):
    if unit not in UNITS:
        raise JobError(f"{where}: unit '{unit}' is not one this re-implementation knows ({', '.join(UNITS)})")
    si_of = {"m": "m", "ft": "m", "m/s": "m/s", "ft/min": "m/s", "N": "N", "rad/s": "rad/s"}
    if si_of[unit] != si_unit:
        raise JobError(f"{where}: unit '{unit}' is not a {si_unit}")
    return number * UNITS[unit] + 0.0


def _only(table, allowed, where):
    extra = sorted(set(table) - set(allowed))
    if extra:
        raise JobError(f"{where}: key(s) {extra} are outside what this re-implementation of the demo covers")


def read_demo_job(path):
    """The demo job's numbers. Strict: a key this re-implementation does not model is an error, so
    that it never silently solves a different problem from derrick's."""
    with open(path, "rb") as f:
        job = tomllib.load(f)
    _only(job, ["name", "description", "rig", "tune", "controller", "scenario"], path)
    rig = job.get("rig", {})
    _only(rig, ["preset", "pipes", "override"], f"{path} [rig]")
    if rig.get("preset", "field") != "field":
        raise JobError(f"{path} [rig]: only the field preset is modelled here")
    params = dict(FIELD_RIG)
    for key, value in rig.get("override", {}).items():
        if key != "actuator_wn":
            raise JobError(f"{path} [rig.override]: only actuator_wn is modelled here, not '{key}'")
        params["actuator_wn"] = _quantity(value, "rad/s", f"{path} [rig.override] actuator_wn")
    tune = job["tune"]
    _only(tune, ["loop", "table", "derivatives", "max_iterations", "dt", "sample_time", "function_tolerance"],
          f"{path} [tune]")
    if tune.get("loop", "vertical") != "vertical" or tune.get("table") != "appendix_b":
        raise JobError(f"{path} [tune]: expected loop = \"vertical\" and table = \"appendix_b\"")
    controller = job["controller"]
    _only(controller, ["type", "preset"], f"{path} [controller]")
    if controller.get("type") != "cpid" or controller.get("preset") != "field_initial":
        raise JobError(f"{path} [controller]: expected type = \"cpid\", preset = \"field_initial\"")
    scenarios = job["scenario"]
    if len(scenarios) != 1:
        raise JobError(f"{path}: expected exactly one [[scenario]]")
    s = scenarios[0]
    _only(s, ["name", "duration", "initial_hook_position", "reference", "disturbance"], f"{path} [[scenario]]")
    ref = s["reference"]
    _only(ref, ["type", "time", "value", "unit"], f"{path} [[scenario]] reference")
    if ref.get("type") != "table":
        raise JobError(f"{path}: the reference must be a table")
    ref_unit = ref.get("unit", "m/s")
    dist = s.get("disturbance", {"type": "sine", "amplitude": 0.0, "frequency": 0.0})
    _only(dist, ["type", "amplitude", "frequency", "phase", "offset"], f"{path} [[scenario]] disturbance")
    if dist.get("type") != "sine":
        raise JobError(f"{path}: the disturbance must be a sine")
    return dict(
        name=job.get("name", ""),
        rig=params,
        pipes=float(rig.get("pipes", 100.0)),
        dt=float(tune.get("dt", 1e-5)),
        sample_time=float(tune.get("sample_time", 1e-4)),
        max_iterations=int(tune.get("max_iterations", 50)),
        function_tolerance=float(tune.get("function_tolerance", DERRICK_DEFAULT_TOLERANCES["function_tolerance"])),
        duration=float(s["duration"]),
        x0=_quantity(s.get("initial_hook_position", 0.0), "m", f"{path} initial_hook_position"),
        ref_t=np.array([float(t) for t in ref["time"]]),
        ref_v=np.array([_to_si(float(v), ref_unit, "m/s", f"{path} reference") for v in ref["value"]]),
        dist_amplitude=float(dist["amplitude"]),
        dist_omega=2.0 * math.pi * float(dist["frequency"]),
        dist_phase=float(dist.get("phase", 0.0)),
        dist_offset=float(dist.get("offset", 0.0)),
    )


# ---------------------------------------------------------------------------------------------
# The closed loop, compiled. Constants travel in one float64 array; the indices below are globals,
# which Numba freezes into the compiled code.
(C_DT, C_H, C_SQRT_H, C_WN2, C_TWO_ZETA_WN, C_TMAX, C_RG, C_LINES, C_R1, C_R2, C_RC, C_LAYER_LEN, C_LAYER_D,
 C_MCA0, C_MCYL0, C_MCA1, C_DISK, C_MPIPES_MTOP, C_BF, C_G, C_KF, C_X0, C_AMP, C_OMEGA, C_PHASE, C_OFFSET,
 C_TORQUE_PER_FORCE, C_FORCE_LIMIT, C_BOUND, C_COUNT) = range(30)


@numba.njit
def _clamp(x, lo, hi):
    # max then min, each keeping its first argument on a tie; a NaN goes to lo.
    a = x if x >= lo else lo
    return a if a <= hi else hi


@numba.njit
def _layer_at(x, c, layers0):
    # The active cable layer (3.4): hoisting (x <= 0) winds layers j, j+1, ... on; lowering unwinds
    # j-1, j-2, ... down to the bare drum. Layer l holds a hook travel of 2.pi.i.(R1 + l.2rc)/n.
    layer = layers0
    if x <= 0.0:
        bound = 0.0
        while True:
            bound -= c[C_LAYER_LEN] * (c[C_R1] + layer * c[C_LAYER_D])
            if x > bound or layer > layers0 + 1000:
                return layer
            layer += 1
    bound = 0.0
    while layer > 0:
        layer -= 1
        bound += c[C_LAYER_LEN] * (c[C_R1] + layer * c[C_LAYER_D])
        if x <= bound:
            return layer
    return 0


@numba.njit
def _hook_load(x, c, layers0):
    """Drum radius (3.4), hoisted mass (3.5)-(3.6), submerged weight (3.13), equivalent mass (3.18)."""
    layer = _layer_at(x, c, layers0)
    r = c[C_R1] + (2.0 * layer) * c[C_RC]
    m_cable = c[C_MCA0] + (c[C_LINES] * x) * c[C_MCA1]
    m_cyl = c[C_MCYL0] - (c[C_LINES] * x) * c[C_MCA1]
    inertia = (0.5 * m_cyl) * (r * r + c[C_R2] * c[C_R2]) + c[C_DISK]  # (3.8)
    m_hook = c[C_MPIPES_MTOP] + m_cable
    weight = (m_hook * c[C_G]) * c[C_BF]
    mass = m_hook + (c[C_LINES] * c[C_LINES]) / (r * r) * inertia
    return r, weight, mass


@numba.njit
def _holding_torque(x, c, layers0):
    # The motor torque that holds the hook still at x off bottom, from (3.19) with v = v' = 0.
    r, weight, _ = _hook_load(x, c, layers0)
    return ((weight - 0.0) * r / c[C_LINES]) / c[C_RG]


@numba.njit
def _derivatives(x0, x1, x2, x3, command, disturbance, c, layers0):
    # (3.1): tau'' = wn^2 (u - tau) - 2 zeta wn tau'; the produced torque saturates.
    d1 = c[C_WN2] * (command - x0) - c[C_TWO_ZETA_WN] * x1
    drum_torque = c[C_RG] * _clamp(x0, -c[C_TMAX], c[C_TMAX])  # (3.2)
    r, weight, mass = _hook_load(x2, c, layers0)
    # (3.19): M v' = Ws - W - (n/r) tau_D - Kf v + Dv, off bottom (W = 0).
    d3 = ((((weight - 0.0) - (c[C_LINES] / r) * drum_torque) - c[C_KF] * x3) + disturbance) / mass
    return x1, d1, x3, d3


@numba.njit
def _reference(t, ref_t, ref_v):
    # Piecewise linear through the table, held outside it.
    n = ref_t.size
    if t <= ref_t[0]:
        return ref_v[0]
    if t >= ref_t[n - 1]:
        return ref_v[n - 1]
    i = 0
    while ref_t[i + 1] <= t:
        i += 1
    w = (t - ref_t[i]) / (ref_t[i + 1] - ref_t[i])
    return ref_v[i] + w * (ref_v[i + 1] - ref_v[i])


def _closed_loop(gains, c, ref_t, ref_v, steps, every, layers0, out):
    """Simulates the loop with the 8 CPID gains and writes sqrt(h).(ref - v) at every controller
    sample into out. Returns 0, or the 1-based step after which the state left the bound."""
    dt = c[C_DT]
    h = c[C_H]
    half = 0.5 * dt
    sixth = dt / 6.0
    po, io, do_, no, pi, ii, di, ni = gains[0], gains[1], gains[2], gains[3], gains[4], gains[5], gains[6], gains[7]
    # Backward-Euler derivative filter of D.N.s/(s + N): d_k = (d_{k-1} + D.N.(e_k - e_{k-1}))/(1 + N.h).
    o_den = 1.0 + no * h
    o_dgain = do_ * no / o_den
    o_dpole = 1.0 / o_den
    i_den = 1.0 + ni * h
    i_dgain = di * ni / i_den
    i_dpole = 1.0 / i_den
    inner_limit = c[C_FORCE_LIMIT]
    inner_sign = (1.0 if pi > 0.0 else -1.0) if pi != 0.0 else (1.0 if ii >= 0.0 else -1.0)

    # Controller state: outer and inner PID (integral, filtered derivative, last input), the
    # previous speed for the acceleration, and which way the inner loop saturated last sample.
    o_int = 0.0
    o_der = 0.0
    o_last = 0.0
    i_int = 0.0
    i_der = 0.0
    i_last = 0.0
    last_v = 0.0
    primed = False
    inner_saturation = 0.0

    # At rest at x0, the actuator already holding the load.
    x2 = c[C_X0]
    x0 = _holding_torque(x2, c, layers0)
    x1 = 0.0
    x3 = 0.0
    command = x0
    index = 0
    for k in range(steps):
        t = k * dt
        disturbance = c[C_OFFSET] + c[C_AMP] * math.sin(c[C_OMEGA] * t + c[C_PHASE])
        if k % every == 0:
            ref = _reference(t, ref_t, ref_v)
            v = x3
            first = not primed
            primed = True
            if first:
                last_v = v  # no acceleration spike on the first sample
            accel = -((v - last_v) / h)  # the hoisting acceleration: v is positive down
            last_v = v
            # Outer PID on the speed error, unlimited; its integral also stops while the inner
            # loop is saturated in the direction it would push.
            e = ref - v
            if first:
                o_last = e  # and no derivative kick
            o_der = o_dpole * o_der + o_dgain * (e - o_last)
            o_last = e
            o_unsat = (po * e + o_der) + o_int
            setpoint = _clamp(o_unsat, -math.inf, math.inf)
            push = io * e
            saturating = (o_unsat > math.inf and push > 0.0) or (o_unsat < -math.inf and push < 0.0)
            blocked = inner_saturation != 0.0 and push * inner_saturation > 0.0
            if not saturating and not blocked:
                o_int = o_int + h * io * e
            # Inner PID on the acceleration error, limited to the actuator's torque as a hook force.
            ei = setpoint - accel
            if first:
                i_last = ei
            i_der = i_dpole * i_der + i_dgain * (ei - i_last)
            i_last = ei
            i_unsat = (pi * ei + i_der) + i_int
            force = _clamp(i_unsat, -inner_limit, inner_limit)
            push = ii * ei
            saturating = (i_unsat > inner_limit and push > 0.0) or (i_unsat < -inner_limit and push < 0.0)
            if not saturating:
                i_int = i_int + h * ii * ei
            excess = i_unsat - force
            if excess == 0.0:
                inner_saturation = 0.0
            else:
                inner_saturation = 1.0 if (excess > 0.0) == (inner_sign > 0.0) else -1.0
            # Hook force -> motor torque at the design radius, plus the holding torque at x.
            command = _holding_torque(x2, c, layers0) + force * c[C_TORQUE_PER_FORCE]
            out[index] = c[C_SQRT_H] * (ref - v)
            index += 1
        # Classic RK4, inputs held over the step.
        k10, k11, k12, k13 = _derivatives(x0, x1, x2, x3, command, disturbance, c, layers0)
        k20, k21, k22, k23 = _derivatives(x0 + half * k10, x1 + half * k11, x2 + half * k12, x3 + half * k13,
                                          command, disturbance, c, layers0)
        k30, k31, k32, k33 = _derivatives(x0 + half * k20, x1 + half * k21, x2 + half * k22, x3 + half * k23,
                                          command, disturbance, c, layers0)
        k40, k41, k42, k43 = _derivatives(x0 + dt * k30, x1 + dt * k31, x2 + dt * k32, x3 + dt * k33,
                                          command, disturbance, c, layers0)
        x0 = x0 + sixth * ((k10 + 2.0 * (k20 + k30)) + k40)
        x1 = x1 + sixth * ((k11 + 2.0 * (k21 + k31)) + k41)
        x2 = x2 + sixth * ((k12 + 2.0 * (k22 + k32)) + k42)
        x3 = x3 + sixth * ((k13 + 2.0 * (k23 + k33)) + k43)
        bound = c[C_BOUND]
        if not (abs(x0) <= bound and abs(x1) <= bound and abs(x2) <= bound and abs(x3) <= bound):
            return k + 1  # also catches NaN
    return 0


_SIGNATURE = "int64(float64[::1], float64[::1], float64[::1], float64[::1], int64, int64, int64, float64[::1])"


class DemoLoop:
    """The demo's closed loop as a residual function of the tuned gains."""

    def __init__(self, job):
        self.job = job
        p = job["rig"]
        self.layers0 = int(p["layers"])
        self.steps = int(round(job["duration"] / job["dt"]))
        self.every = int(round(job["sample_time"] / job["dt"]))
        if abs(job["sample_time"] / job["dt"] - self.every) > 1e-9 * self.every:
            raise JobError("sample_time must be a multiple of dt")
        self.num_residuals = len(range(0, self.steps, self.every))
        c = np.zeros(C_COUNT)
        c[C_DT] = job["dt"]
        c[C_H] = job["sample_time"]
        c[C_SQRT_H] = math.sqrt(job["sample_time"])
        c[C_WN2] = p["actuator_wn"] * p["actuator_wn"]
        c[C_TWO_ZETA_WN] = 2.0 * p["actuator_zeta"] * p["actuator_wn"]
        c[C_TMAX] = p["drawworks_torque_max"]
        c[C_RG] = p["rg"]
        c[C_LINES] = p["lines"]
        c[C_R1] = p["r1"]
        c[C_R2] = p["r2"]
        c[C_RC] = p["r_cable"]
        c[C_LAYER_LEN] = 2.0 * math.pi * p["rows"] / p["lines"]
        c[C_LAYER_D] = 2.0 * p["r_cable"]
        c[C_MCA0] = p["m_cable0"]
        c[C_MCYL0] = p["m_cyl0"]
        c[C_MCA1] = p["m_cable_per_m"]
        c[C_DISK] = p["m_disk"] * p["r_disk"] * p["r_disk"]  # two discs of m.r^2/2 each
        c[C_MPIPES_MTOP] = job["pipes"] * p["pipe_mass"] + p["m_top"]
        c[C_BF] = 1.0 - p["mud_density"] / p["hook_density"] if p["mud_density"] > 0.0 else 1.0  # (3.13)
        c[C_G] = p["g"]
        c[C_KF] = p["mud_friction"]
        c[C_X0] = job["x0"]
        c[C_AMP] = job["dist_amplitude"]
        c[C_OMEGA] = job["dist_omega"]
        c[C_PHASE] = job["dist_phase"]
        c[C_OFFSET] = job["dist_offset"]
        # The CPID's newtons at the hook -> motor torque: tau_M = u.r/(n.RG) (3.2), (3.19), at the
        # drum radius of x = 0 (layer j); the torque limit in the same units.
        r0 = p["r1"] + (2.0 * self.layers0) * p["r_cable"]
        c[C_TORQUE_PER_FORCE] = r0 / (p["lines"] * p["rg"])
        c[C_FORCE_LIMIT] = p["drawworks_torque_max"] / c[C_TORQUE_PER_FORCE]
        c[C_BOUND] = STATE_BOUND
        self.c = c
        self.ref_t = np.ascontiguousarray(job["ref_t"], dtype=np.float64)
        self.ref_v = np.ascontiguousarray(job["ref_v"], dtype=np.float64)
        self.kernel = None
        self.compile_s = None
        self.simulations = 0

    def compile(self):
        t0 = time.perf_counter()
        self.kernel = numba.njit(_SIGNATURE, nogil=True, cache=False)(_closed_loop)
        self.compile_s = time.perf_counter() - t0

    def residuals(self, gains):
        """sqrt(h).(ref - v) at each controller sample; NaN everywhere if the loop diverges, which
        makes SciPy's trf reject the step (derrick's residual returns false there)."""
        out = np.empty(self.num_residuals)
        g = np.ascontiguousarray(gains, dtype=np.float64)
        diverged = self.kernel(g, self.c, self.ref_t, self.ref_v, self.steps, self.every, self.layers0, out)
        self.simulations += 1
        if diverged:
            out[:] = np.nan
        return out


# ---------------------------------------------------------------------------------------------
# SciPy's "2-point" rule, written out for the two-thread Jacobian.
EPS = np.finfo(np.float64).eps


def two_point_steps(x, lb, ub):
    """The forward-difference steps least_squares(jac="2-point") takes (scipy.optimize._numdiff,
    rel_step None): h = sqrt(eps).sign(x).max(1, |x|), turned round where x + h leaves the box and
    -h fits, else the largest step that fits."""
    sign = (x >= 0).astype(float) * 2 - 1
    h = EPS ** 0.5 * sign * np.maximum(1.0, np.abs(x))
    lower_dist = x - lb
    upper_dist = ub - x
    trial = x + h
    violated = (trial < lb) | (trial > ub)
    fitting = np.abs(h) <= np.maximum(lower_dist, upper_dist)
    h[violated & fitting] *= -1
    forward = (upper_dist >= lower_dist) & ~fitting
    h[forward] = upper_dist[forward]
    backward = (upper_dist < lower_dist) & ~fitting
    h[backward] = -lower_dist[backward]
    return h


class ParallelJacobian:
    """The 2-point Jacobian with its n columns simulated on `threads` threads. SciPy calls a
    callable jac with x only; its residuals at x are those of the last fun call (least_squares
    computes J right after accepting the point it just evaluated), kept here."""

    def __init__(self, fun, lb, ub, threads):
        self.fun, self.lb, self.ub = fun, lb, ub
        self.pool = ThreadPoolExecutor(max_workers=threads)
        self.last_x = None
        self.last_f = None

    def residuals(self, x):
        f = self.fun(x)
        self.last_x, self.last_f = np.array(x, copy=True), f
        return f

    def __call__(self, x):
        if self.last_x is not None and np.array_equal(x, self.last_x):
            f0 = self.last_f
        else:
            f0 = self.residuals(x)
        h = two_point_steps(x, self.lb, self.ub)
        jt = np.empty((x.size, f0.size))

        def column(i):
            xi = x.copy()
            xi[i] = x[i] + h[i]
            dx = xi[i] - x[i]  # the step as represented, as SciPy recomputes it
            jt[i] = (self.fun(xi) - f0) / dx

        list(self.pool.map(column, range(x.size)))
        return jt.T

    def close(self):
        self.pool.shutdown()


# ---------------------------------------------------------------------------------------------
def check_against_derrick(loop, names, p0, lower, upper, scale, derrick_dir):
    """Stops (exit 3) unless this loop's residuals at the start equal derrick's to 1e-12 relative,
    and unless the tuned rows are derrick's."""
    with open(os.path.join(derrick_dir, "problem.json")) as f:
        problem = json.load(f)
    rows = [(r["name"], r["initial"], r["lower"], r["upper"], r["scale"]) for r in problem["parameters"]]
    mine = list(zip(names, p0, lower, upper, scale))
    if rows != [tuple(m) for m in mine]:
        print("check FAILED: derrick's parameter rows differ from Appendix B as written here:\n"
              f"  derrick: {rows}\n  here:    {mine}")
        sys.exit(3)
    if list(problem.get("evaluated_at", [])) != list(p0):
        print("check FAILED: derrick's residuals were not evaluated at the initial gains "
              f"({problem.get('evaluated_at')}); rerun demo_residuals without --gains")
        sys.exit(3)
    derrick = np.fromfile(os.path.join(derrick_dir, problem["residuals_file"]), dtype="<f8")
    r = loop.residuals(p0)
    if derrick.size != r.size:
        print(f"check FAILED: derrick has {derrick.size} residuals, this loop {r.size}")
        sys.exit(3)
    scale_r = float(np.max(np.abs(derrick)))
    max_diff = float(np.max(np.abs(r - derrick)))
    relative = max_diff / scale_r if scale_r > 0 else max_diff
    identical = int(np.count_nonzero(r == derrick))
    result = dict(max_abs_diff=max_diff, max_abs_residual=scale_r, relative=relative,
                  bit_identical=identical, num_residuals=int(r.size),
                  cost_here=float(np.dot(r, r)), cost_derrick=float(np.dot(derrick, derrick)))
    if not (relative <= 1e-12):
        first = int(np.argmax(np.abs(r - derrick) > 1e-12 * scale_r))
        print(f"check FAILED: the residuals at the initial gains differ from derrick's by "
              f"max|dr|/max|r| = {relative:.3e} > 1e-12 (first at sample {first}, t = "
              f"{first * loop.job['sample_time']:.4f} s: here {r[first]:.17g}, derrick {derrick[first]:.17g}). "
              "The two codes do not solve the same problem; no timing is reported.")
        sys.exit(3)
    return result


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--job", default=os.path.join(here, "..", "..", "examples", "tune_vertical_cpid.toml"))
    ap.add_argument("--derrick-residuals", required=True, metavar="DIR",
                    help="folder written by demo_residuals at the initial gains (problem.json, residuals.f64)")
    ap.add_argument("--threads", type=int, choices=(1, 2), default=1)
    ap.add_argument("--json", help="write the result here")
    ap.add_argument("--check-only", action="store_true", help="compile, check against derrick, stop")
    ap.add_argument("--verify-jacobian", action="store_true",
                    help="also check that the two-thread Jacobian equals SciPy's 2-point one at the start")
    args = ap.parse_args(argv)

    try:
        job = read_demo_job(args.job)
        loop = DemoLoop(job)
    except (JobError, KeyError, ValueError, OSError) as e:
        print(f"tune_vertical_cpid_scipy: bad job: {e}", file=sys.stderr)
        return 2
    names = [r[0] for r in APPENDIX_B_CPID]
    p0 = np.array([r[1] for r in APPENDIX_B_CPID])
    lower = np.array([r[2] for r in APPENDIX_B_CPID])
    upper = np.array([r[3] for r in APPENDIX_B_CPID])
    scale = np.array([r[4] for r in APPENDIX_B_CPID])

    loop.compile()
    t0 = time.perf_counter()
    check = check_against_derrick(loop, names, p0, lower, upper, scale, args.derrick_residuals)
    check_s = time.perf_counter() - t0
    initial_cost = check["cost_here"]
    result = dict(route="scipy_trf_numba", threads=args.threads, check=check, check_s=check_s,
                  numba_compile_s=loop.compile_s, import_s=T_IMPORTED - T_START,
                  versions=dict(python=sys.version.split()[0], numpy=np.__version__, scipy=scipy.__version__,
                                numba=numba.__version__))

    jacobian_check = None
    if args.verify_jacobian:
        from scipy.optimize._numdiff import approx_derivative  # what jac="2-point" calls
        f0 = loop.residuals(p0)
        reference = approx_derivative(loop.residuals, p0, method="2-point", f0=f0, bounds=(lower, upper))
        pj = ParallelJacobian(loop.residuals, lower, upper, 2)
        pj.last_x, pj.last_f = p0.copy(), f0
        mine = pj(p0)
        pj.close()
        jacobian_check = dict(identical=bool(np.array_equal(mine, reference)),
                              max_abs_diff=float(np.max(np.abs(mine - reference))))
        result["jacobian_check"] = jacobian_check
        print(f"two-thread Jacobian vs SciPy's 2-point at the start: "
              f"{'bit-identical' if jacobian_check['identical'] else 'max |dJ| = %.3e' % jacobian_check['max_abs_diff']}")

    print(f"check: {check['num_residuals']} residuals, max|dr|/max|r| = {check['relative']:.3e} "
          f"({check['bit_identical']} bit-identical), sum r^2 = {initial_cost:.10e}")
    if args.check_only:
        if args.json:
            with open(args.json, "w") as f:
                json.dump(result, f, indent=2)
        return 0

    # derrick's stopping rules, mapped onto SciPy's (README.md explains each):
    #  - ftol: both are the relative decrease of the cost in one step;
    #  - xtol: derrick stops on a step below 1e-6 in scale units; SciPy's test is
    #    ||dp|| < xtol.(xtol + ||p||) in p units, and ||p|| ~ 8.6e7 (Io), so the same step size is
    #    xtol = 1e-6.||scale|| / ||p0||;
    #  - gtol: derrick's is 1e-10 relative to the initial cost; SciPy's is absolute, on its scaled
    #    gradient of cost/2, so gtol = 1e-10 . sum r^2(p0). SciPy warns that such a gtol is below
    #    machine epsilon; it is still tested as written.
    #  - max_nfev: derrick's 50 iterations (trial steps) plus the start.
    tol = DERRICK_DEFAULT_TOLERANCES
    ftol = job["function_tolerance"]
    xtol = tol["parameter_tolerance"] * float(np.linalg.norm(scale)) / float(np.linalg.norm(p0))
    gtol = tol["gradient_tolerance"] * initial_cost
    max_nfev = job["max_iterations"] + 1
    result["tolerances"] = dict(ftol=ftol, xtol=xtol, gtol=gtol, max_nfev=max_nfev, x_scale=scale.tolist())

    import warnings
    parallel = None
    loop.simulations = 0
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Setting `gtol` below the machine epsilon")
        t0 = time.perf_counter()
        if args.threads == 1:
            sol = least_squares(loop.residuals, p0, jac="2-point", bounds=(lower, upper), method="trf",
                                x_scale=scale, ftol=ftol, xtol=xtol, gtol=gtol, max_nfev=max_nfev)
        else:
            parallel = ParallelJacobian(loop.residuals, lower, upper, args.threads)
            sol = least_squares(parallel.residuals, p0, jac=parallel, bounds=(lower, upper), method="trf",
                                x_scale=scale, ftol=ftol, xtol=xtol, gtol=gtol, max_nfev=max_nfev)
        solver_s = time.perf_counter() - t0
    if parallel:
        parallel.close()
    final_cost = float(np.dot(sol.fun, sol.fun))
    at_bound = ["lower" if a < 0 else "upper" if a > 0 else "" for a in sol.active_mask]  # SciPy's view
    # derrick's optimality measure (LeastSquaresResult::optimality) at SciPy's end point, from SciPy's
    # last finite-difference gradient: max_i |P_i(df/dz_i)| / f, f = sum r^2, z = p/scale, P_i
    # zeroing a component that pushes a variable on a bound out of the box. trf keeps its iterates
    # strictly inside the box, so "on a bound" is taken here as within derrick's parameter_tolerance
    # (1e-6 scale units) of it; SciPy's own active_mask (tolerance ~xtol) misses some of those.
    grad_z = 2.0 * np.asarray(sol.grad) * scale
    near = tol["parameter_tolerance"] * scale
    on_lower, on_upper = sol.x - lower <= near, upper - sol.x <= near
    projected = np.where((on_lower & (grad_z > 0)) | (on_upper & (grad_z < 0)), 0.0, grad_z)
    optimality_derrick = float(np.max(np.abs(projected)) / max(final_cost, EPS ** 0.5 * initial_cost))
    result.update(
        solver_wall_s=solver_s,
        nfev=int(sol.nfev),
        njev=int(sol.njev),
        simulations=int(loop.simulations),
        initial_cost=initial_cost,
        final_cost=final_cost,
        status=int(sol.status),
        message=str(sol.message),
        optimality=float(sol.optimality),
        optimality_relative_per_scale_fd=optimality_derrick,
        near_bound=[n for n, lo, up in zip(names, on_lower, on_upper) if lo or up],
        x=[float(v) for v in sol.x],
        active=dict(zip(names, at_bound)),
        wall_before_exit_s=time.perf_counter() - T_START,
    )
    print(f"scipy trf, {args.threads} thread(s): nfev {sol.nfev}, njev {sol.njev}, {loop.simulations} simulations, "
          f"sum r^2 {initial_cost:.6e} -> {final_cost:.10e}, {solver_s:.3f} s ({sol.message})")
    print(f"  derrick's optimality measure at this end point (finite-difference gradient): {optimality_derrick:.3e}")
    for n, v, a in zip(names, sol.x, at_bound):
        print(f"  {n} = {v:.10g}{'  (' + a + ' bound)' if a else ''}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
