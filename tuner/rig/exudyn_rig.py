"""The 002 seat as a planar multibody model on Exudyn, built from a seat file (``hardpoints.read_seat``).

Bodies (RigidBody2D unless noted; x forward, z up): the base plate, arm A (pinned to the base, its
front roller in the top frame's track), arm B (pinned to the top frame, its roller on the base
track), the top frame, and the payload (a mass point on the cushion). Joints: three revolute joints
(base pivot, centre pivot, top pivot) and two point-on-line joints (``JointPrismatic2D`` without
rotation constraint) for the rollers; the base plate's x and rotation are locked and its z coordinate
is driven (a ``CoordinateConstraint`` whose offset a pre-step function sets to the value at the step's
end) by the base displacement, the exact double integral of the recorded acceleration taken linear
between samples, from rest (the same input the lumped kernel sees). Forces, each from the seat file's own data and not from the lumped equations:

* air spring and damper: ``SpringDamper`` connectors between their attachment points, force from the
  same curve tables (air spring push force plus its internal viscous damping; damper force of the
  extension rate);
* cushion: a spring-damper between a frame point and the payload (vertical k, c; a stiff horizontal
  spring keeps the payload over the frame);
* centre-pivot friction: a torque between the arms' rotation coordinates, smoothed Coulomb with
  static-to-dynamic (Stribeck) blend, normal load the static spring force; roller friction: a force on
  each roller along its track against its rolling speed (rolling plus bearing coefficient of 002
  Table 5.1, normal load half the frame's and payload's weight), entered by virtual work on the arm's
  rotation coordinate;
* end stops: a one-sided spring between the base plate's and the frame's vertical coordinates;
* gravity on every body.

The force laws are Python functions recorded once as Exudyn symbolic user functions (evaluated in
C++; ``symbolic=False`` runs them as Python callbacks, with the same numbers, tests/test_rig.py): a
Python call per connector and Newton iteration was most of the run's time.

Arms are uniform bars (mass m_arms/2 each, inertia m L^2/12). Integrated with Exudyn's implicit
generalised-alpha solver at a fixed step, from the static equilibrium found by its static solver.
``terms`` switches friction, stops and the linkage's geometry ("geometry": off puts the spring and the
damper on the frame vertically with the design motion ratios, for the large-amplitude comparison).
"""

from __future__ import annotations

import contextlib
import io
import math
from dataclasses import dataclass

import numpy as np

from ..errors import TunerInputError
from ..units import STANDARD_GRAVITY_M_S2

TERMS = ("friction", "stops", "geometry")
G_M_S2 = STANDARD_GRAVITY_M_S2


@dataclass(frozen=True)
class RigResult:
    time: np.ndarray  # [s]
    seat_acc: np.ndarray  # payload absolute vertical acceleration [m/s^2]
    frame_acc: np.ndarray  # top frame absolute vertical acceleration [m/s^2]
    travel: np.ndarray  # frame minus base, from static [m]
    wall_s: float  # wall-clock time of the dynamic solve [s], every attempt
    step_s: float = 0.0  # the time step that integrated the run [s]
    refinement: int = 1  # the file's step divided by this when Newton failed at it (``build_and_run``)


RETRY_REFINEMENTS = (1, 2, 4)  # the step divided by these in turn when Newton fails (``build_and_run``)


def base_motion(base_acc: np.ndarray, fs_hz: float):
    """Displacement and velocity at the samples of the acceleration taken linear between samples,
    from rest (exact: cubic displacement within each interval)."""
    dt = 1.0 / fs_hz
    a = np.asarray(base_acc, dtype=float)
    v = np.concatenate([[0.0], np.cumsum(0.5 * dt * (a[:-1] + a[1:]))])
    dz = dt * v[:-1] + dt * dt * (2 * a[:-1] + a[1:]) / 6.0
    z = np.concatenate([[0.0], np.cumsum(dz)])
    return z, v


def _table_function(table, scale=1.0, ops=None):
    """``scale`` times a ``CurveTable`` in plain Python: the kernel's own ``curve_value`` run on
    Python floats (its ``py_func``; no numba dispatch per call), so the rig's curve is the kernel's
    bit for bit. ``ops``: {"min": ..., "max": ...} to run the same code on other numbers (Exudyn's
    symbolic ones, which record it once as an expression tree evaluated in C++)."""
    import types

    from ..models.curve_table import curve_value

    evaluate, arrays = curve_value.py_func, tuple(a.tolist() for a in table.arrays)
    if ops:
        evaluate = types.FunctionType(evaluate.__code__, {**evaluate.__globals__, **ops}, evaluate.__name__)

    def value(x):
        return scale * evaluate(x, arrays)

    return value


def build_and_run(
    setup, params: dict, base_acc, fs_hz: float, *, step_s: float, terms=TERMS, source="<rig>", symbolic: bool = True
):
    """Build the rig for ``setup`` with parameter values ``params`` (name -> SI), drive it with
    ``base_acc`` [m/s^2] at ``fs_hz`` and return a ``RigResult`` at the record's samples."""
    import time as _time

    import exudyn as exu
    from exudyn.itemInterface import (
        CartesianSpringDamper,
        CoordinateConstraint,
        CoordinateSpringDamper,
        Force,
        MarkerBodyPosition,
        MarkerBodyRigid,
        MarkerNodeCoordinate,
        MassPoint2D,
        NodePoint2D,
        NodePointGround,
        NodeRigidBody2D,
        ObjectGround,
        PrismaticJoint2D,
        RevoluteJoint2D,
        RigidBody2D,
        SensorBody,
        SpringDamper,
    )

    from ..models import air_seat, scissor

    unknown = set(terms) - set(TERMS)
    if unknown:
        raise ValueError(f"unknown rig terms {sorted(unknown)}; choose from {TERMS}")
    link = setup.linkage
    L = link.arm_length_m
    h_d = link.design_height_m
    s0, c0 = link.design_angle()
    p = dict(zip(air_seat.PARAMETER_NAMES, map(float, setup.parameter_matrix(params)[0])))
    m_arm = 0.5 * p["m_arms"]
    coef = air_seat.kernel_coefficients(setup, setup.parameter_matrix(params))[0]
    c_air = float(coef[air_seat.KERNEL_COEFFICIENTS.index("c_air")])

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    # The force laws below are written with mn / mx / sin and recorded once as Exudyn symbolic user
    # functions (expression trees evaluated in C++): a Python callback per Newton iteration and
    # connector cost most of the run's time. ``symbolic`` False runs the same functions in Python.
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    esym = exu.symbolic
    ops = {"min": esym.min, "max": esym.max, "sin": esym.sin} if symbolic else {"min": min, "max": max, "sin": math.sin}
    mn, mx, sin = ops["min"], ops["max"], ops["sin"]
    recorded = []

    def add_force_law(obj, fn):
        item = mbs.AddObject(obj)
        if symbolic:
            uf = CreateSymbolicUserFunction(mbs, fn, "springForceUserFunction", item)
            mbs.SetObjectParameter(item, "springForceUserFunction", uf)
            recorded.append(uf)  # the expression tree must outlive the solve
        return item

    mbs.AddObject(ObjectGround(referencePosition=[0, 0, 0]))
    n_ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
    m_gc = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))

    def body(x, z, phi, mass, inertia):
        n = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[x, z, phi]))
        o = mbs.AddObject(RigidBody2D(mass=mass, inertia=inertia, nodeNumber=n))
        mbs.AddLoad(
            Force(
                markerNumber=mbs.AddMarker(MarkerBodyPosition(bodyNumber=o, localPosition=[0, 0, 0])),
                loadVector=[0, -mass * G_M_S2, 0],
            )
        )
        return n, o

    def local(o_xy, phi, point):
        """Body-local coordinates of a global design point, for a body at o_xy with angle phi."""
        d = np.subtract(point, o_xy)
        c, s = math.cos(phi), math.sin(phi)
        return [c * d[0] + s * d[1], -s * d[0] + c * d[1], 0.0]

    # bodies at the design height; the static solve moves them to equilibrium
    theta0 = math.asin(s0)
    cp = np.array(link.center_pivot)
    base_xy = (0.5 * L * c0 + link.arm_a_base_pivot[0], link.arm_a_base_pivot[1])
    frame_xy = (0.5 * L * c0 + link.arm_b_top_pivot[0], link.arm_b_top_pivot[1])
    n_base, o_base = body(*base_xy, 0.0, 50.0, 5.0)
    n_a, o_a = body(*cp, theta0, m_arm, m_arm * L * L / 12)
    n_b, o_b = body(*cp, -theta0, m_arm, m_arm * L * L / 12)
    n_f, o_f = body(*frame_xy, 0.0, p["m_frame"], 0.3 * p["m_frame"] * 0.1)
    where = {
        "base": (o_base, base_xy, 0.0),
        "arm_a": (o_a, cp, theta0),
        "arm_b": (o_b, cp, -theta0),
        "frame": (o_f, frame_xy, 0.0),
    }

    def marker(body_name, point, rigid=False):
        o, xy, phi = where[body_name]
        kind = MarkerBodyRigid if rigid else MarkerBodyPosition
        return mbs.AddMarker(kind(bodyNumber=o, localPosition=local(xy, phi, point)))

    # base plate: x and rotation locked, z driven by the recorded motion
    z_base, v_base = base_motion(base_acc, fs_hz)
    acc = np.asarray(base_acc, dtype=float)
    dt = 1.0 / fs_hz
    n_t = len(acc)

    def base_z(t):
        k = min(int(t * fs_hz), n_t - 2)
        tau = t - k * dt
        return z_base[k] + v_base[k] * tau + acc[k] * tau * tau / 2 + (acc[k + 1] - acc[k]) * tau**3 / (6 * dt)

    for coord in (0, 2):
        mbs.AddObject(
            CoordinateConstraint(
                markerNumbers=[m_gc, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_base, coordinate=coord))]
            )
        )
    m_base_z = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_base, coordinate=1))
    o_drive = mbs.AddObject(CoordinateConstraint(markerNumbers=[m_gc, m_base_z], offset=0.0))

    def drive(mbs_, t):
        # the implicit solver satisfies the constraint at the step's end, the time Exudyn passes here:
        # one Python call per step instead of one per Newton iteration (static solve: base at rest)
        mbs_.SetObjectParameter(o_drive, "offset", base_z(t))
        return True

    # linkage joints
    mbs.AddObject(
        RevoluteJoint2D(markerNumbers=[marker("base", link.arm_a_base_pivot), marker("arm_a", link.arm_a_base_pivot)])
    )
    mbs.AddObject(
        RevoluteJoint2D(markerNumbers=[marker("arm_a", link.center_pivot), marker("arm_b", link.center_pivot)])
    )
    mbs.AddObject(
        RevoluteJoint2D(markerNumbers=[marker("frame", link.arm_b_top_pivot), marker("arm_b", link.arm_b_top_pivot)])
    )
    # rollers: point on line, (p_track - p_roller) . n = 0 with n normal to the track in the track's
    # frame (Exudyn takes the normal in marker 1's frame, so the track is marker 1)
    for arm, track, point in (("arm_a", "frame", link.arm_a_top_roller), ("arm_b", "base", link.arm_b_base_roller)):
        mbs.AddObject(
            PrismaticJoint2D(
                markerNumbers=[marker(arm, point, True), marker(track, point, True)],
                axisMarker0=[1, 0, 0],
                normalMarker1=[0, 1, 0],
                constrainRotation=False,
            )
        )

    # air spring and damper (with "geometry" off: vertical, at the design motion ratios, on the frame)
    air = _table_function(setup.spring, p["spring_scale"], ops)
    damp = _table_function(setup.damper, p["damper_scale"], ops)
    if "geometry" in terms:

        def spring_uf(mbs_, t, item, dl, dl_t, k, d, f0):
            return -air(dl) + c_air * dl_t

        def damper_uf(mbs_, t, item, dl, dl_t, k, d, f0):
            return damp(dl_t)

        for conn, uf in ((link.spring, spring_uf), (link.damper, damper_uf)):
            add_force_law(
                SpringDamper(
                    markerNumbers=[marker(conn.lower_body, conn.lower), marker(conn.upper_body, conn.upper)],
                    referenceLength=0.0,
                    springForceUserFunction=uf,
                ),
                uf,
            )
    else:
        l_s0, r_s0 = (float(v[0]) for v in scissor.lengths_and_ratios(link, link.spring, h_d))
        _, r_d0 = (float(v[0]) for v in scissor.lengths_and_ratios(link, link.damper, h_d))

        def vertical_uf(mbs_, t, item, u, v, k, d, off):
            # u = frame z - base z minus its design value: forces of both elements reflected to the frame
            push = air(l_s0 + r_s0 * u) - c_air * r_s0 * v
            return -(push * r_s0 - damp(r_d0 * v) * r_d0)

        add_force_law(
            CoordinateSpringDamper(
                markerNumbers=[m_base_z, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_f, coordinate=1))],
                springForceUserFunction=vertical_uf,
            ),
            vertical_uf,
        )

    # cushion and payload
    seat_point = (frame_xy[0], frame_xy[1] + 0.1)
    n_p = mbs.AddNode(NodePoint2D(referenceCoordinates=list(seat_point)))
    o_p = mbs.AddObject(MassPoint2D(mass=p["m_payload"], nodeNumber=n_p))
    m_p = mbs.AddMarker(MarkerBodyPosition(bodyNumber=o_p, localPosition=[0, 0, 0]))
    mbs.AddLoad(Force(markerNumber=m_p, loadVector=[0, -p["m_payload"] * G_M_S2, 0]))
    mbs.AddObject(
        CartesianSpringDamper(
            markerNumbers=[marker("frame", seat_point), m_p],
            stiffness=[10 * p["k_cushion"], p["k_cushion"], 0],
            damping=[10 * p["c_cushion"], p["c_cushion"], 0],
        )
    )

    # end stops between base plate and frame vertical coordinates (contact on the real travel)
    m_frame_z = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_f, coordinate=1))
    if "stops" in terms:
        lo, hi = (h - h_d for h in link.stops_h)
        k_stop = p["k_stop"]

        def stop_uf(mbs_, t, item, u, v, k, d, off):
            return -k_stop * (mx(lo - u, 0.0) - mx(u - hi, 0.0))

        add_force_law(
            CoordinateSpringDamper(markerNumbers=[m_base_z, m_frame_z], springForceUserFunction=stop_uf), stop_uf
        )

    if "friction" in terms:
        spring_static = p["spring_scale"] * float(
            setup.spring(scissor.lengths_and_ratios(link, link.spring, h_d)[0][0])
        )
        torque_s = p["mu_static"] * spring_static * setup.pin_radius_m
        torque_d = p["mu_dynamic"] * spring_static * setup.pin_radius_m
        # the lumped model's smoothing widths, expressed at the joint (2 theta' = 2 h' / (L cos theta))
        eps_w = 2.0 * setup.friction_width_m_s / (L * c0)
        vs_w = 2.0 * setup.stribeck_velocity_m_s / (L * c0)

        def pivot_uf(mbs_, t, item, u, w, k, d, off):
            z = w / vs_w
            return (torque_d + (torque_s - torque_d) / (1.0 + z * z)) * mn(mx(w / eps_w, -1.0), 1.0)

        add_force_law(
            CoordinateSpringDamper(
                markerNumbers=[
                    mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_a, coordinate=2)),
                    mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_b, coordinate=2)),
                ],
                springForceUserFunction=pivot_uf,
            ),
            pivot_uf,
        )
        n_roller = 0.5 * (p["m_payload"] + p["m_frame"]) * G_M_S2
        f_roll = n_roller * (p["mu_rolling"] + p["mu_bearing"] * setup.bearing_radius_m / setup.roller_radius_m)
        eps_x = setup.friction_width_m_s * s0 / c0  # the lumped width at the roller (speed h' tan theta)

        # Each roller's force F along its track does virtual work F dx_r with x_r = x_pivot + L cos(phi)
        # (phi the arm's angle; its pivot does not move along x), so it enters as the generalised force
        # F dx_r/dphi on the arm's rotation coordinate: exact for the motion, and much cheaper in Exudyn
        # than a load reading marker velocities.
        def roller_law(phi0):
            def roller_uf(mbs_, t, item, u, w, k, d, off):
                dx = -L * sin(phi0 + u)
                return f_roll * mn(mx(dx * w / eps_x, -1.0), 1.0) * dx

            return roller_uf

        for node, phi0 in ((n_a, theta0), (n_b, -theta0)):
            roller_uf = roller_law(phi0)
            add_force_law(
                CoordinateSpringDamper(
                    markerNumbers=[m_gc, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=2))],
                    springForceUserFunction=roller_uf,
                ),
                roller_uf,
            )

    s_seat = mbs.AddSensor(
        SensorBody(
            bodyNumber=o_p,
            outputVariableType=exu.OutputVariableType.Acceleration,
            storeInternal=True,
            writeToFile=False,
        )
    )
    s_frame = mbs.AddSensor(
        SensorBody(
            bodyNumber=o_f,
            outputVariableType=exu.OutputVariableType.Acceleration,
            storeInternal=True,
            writeToFile=False,
        )
    )
    s_frame_z = mbs.AddSensor(
        SensorBody(
            bodyNumber=o_f, outputVariableType=exu.OutputVariableType.Position, storeInternal=True, writeToFile=False
        )
    )
    s_base_z = mbs.AddSensor(
        SensorBody(
            bodyNumber=o_base, outputVariableType=exu.OutputVariableType.Position, storeInternal=True, writeToFile=False
        )
    )
    try:
        mbs.Assemble()
    except Exception as exc:  # Exudyn raises its own error types for inconsistent models
        raise TunerInputError(
            f"the rig cannot assemble: {exc}",
            source=source,
            fix="check the hardpoints (tuner/datasets/air_seat/seat.toml shows a consistent set)",
        ) from None

    # static equilibrium under gravity (base at rest), then the dynamic run from there
    st = exu.SimulationSettings()
    st.solution.file.write = False
    st.staticSolver.newton.relativeTolerance = 1e-10
    st.staticSolver.newton.absoluteTolerance = 1e-10
    st.staticSolver.numberOfLoadSteps = 10
    st.staticSolver.verboseMode = 0
    st.staticSolver.newton.maxIterations = 50
    if not exu.SolveStatic(mbs, st, showHints=False, showCausingItems=False):
        raise TunerInputError(
            "the rig found no static equilibrium: the air spring cannot carry the payload inside the travel",
            source=source,
            fix="check spring_scale, the masses and the spring curve against the load",
        )
    q = mbs.systemData.GetODE2Coordinates()
    h_static = h_d + q[mbs.GetNodeODE2Index(n_f) + 1]
    if not link.stops_h[0] < h_static < link.stops_h[1]:
        raise TunerInputError(
            f"the rig rests on its end stop (pivot-line height {h_static:.4f} m, stops "
            f"{link.stops_h[0]:g}-{link.stops_h[1]:g} m): the air spring does not carry the payload "
            "inside the travel",
            source=source,
            where="key parameters.spring_scale",
            fix="raise spring_scale (charging pressure) or lower m_payload so the seat floats between the stops",
        )

    sim = exu.SimulationSettings()
    sim.solution.file.write = False
    sim.solution.sensors.writePeriod = dt
    sim.timeIntegration.endTime = (n_t - 1) * dt
    n_sub = max(1, int(round(dt / step_s)))
    sim.timeIntegration.verboseMode = 0
    sim.timeIntegration.generalizedAlpha.spectralRadius = 0.9
    sim.timeIntegration.generalizedAlpha.computeInitialAccelerations = True
    sim.timeIntegration.newton.useModifiedNewton = True
    sim.timeIntegration.newton.relativeTolerance = 1e-8
    sim.timeIntegration.newton.absoluteTolerance = 1e-6
    sim.timeIntegration.adaptiveStep = False
    sim.show.statistics = False
    sim.show.computationTime = False
    mbs.SetPreStepUserFunction(drive)
    # Why retries at a finer step and not Exudyn's adaptive step: an adaptive step leaves the
    # sensors' samples off the record's time grid (by up to a quarter sample, measured), while a step
    # that divides the sample interval keeps every sample on it. Stiff friction or stops can make the
    # modified Newton fail at the file's step; the run is then repeated from rest at half and a
    # quarter of it, and the result says which step it took.
    t0 = _time.perf_counter()
    ok, refine = False, 1
    for refine in RETRY_REFINEMENTS:
        sim.timeIntegration.numberOfSteps = (n_t - 1) * n_sub * refine
        mbs.systemData.SetODE2Coordinates(q, exu.ConfigurationType.Initial)
        mbs.systemData.SetODE2Coordinates_t(np.zeros(len(q)), exu.ConfigurationType.Initial)
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # its failure banner: we say it ourselves
                ok = exu.SolveDynamic(mbs, sim, showHints=False, showCausingItems=False)
        except exu.SolverError:  # how Exudyn reports that Newton gave up (other errors are not retried)
            ok = False
        if ok:
            break
    wall = _time.perf_counter() - t0
    if not ok:
        raise TunerInputError(
            f"the rig's time integration failed: Newton did not converge even at 1/{refine} "
            f"of the step ({dt / n_sub:g} s)",
            source=source,
            fix="lower [rig] step_s, or check the curves for jumps and the friction and stop "
            "stiffness for values far beyond the seat's",
        )
    seat = mbs.GetSensorStoredData(s_seat)
    frame = mbs.GetSensorStoredData(s_frame)
    fz = mbs.GetSensorStoredData(s_frame_z)
    bz = mbs.GetSensorStoredData(s_base_z)
    m = min(n_t, len(seat))
    travel = fz[:m, 2] - bz[:m, 2]
    travel = travel - travel[0]
    return RigResult(
        time=np.arange(m) * dt,
        seat_acc=seat[:m, 2],
        frame_acc=frame[:m, 2],
        travel=travel,
        wall_s=wall,
        step_s=dt / (n_sub * refine),
        refinement=refine,
    )
