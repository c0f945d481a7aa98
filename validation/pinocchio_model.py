"""The tractor's kinematic tree (loops cut) as a Pinocchio model, built from
the parameter set only (points, masses, mass centres, principal inertias,
gravity) and the joint definitions of derive/tractor.py, never from the
generated code; the map between our states and Pinocchio's (q, v).

Conventions (derived, and checked by validation/crosscheck.py):

* our dynamic rows are ``M(q) [u_ind'; a_dep] - f - G^T lambda`` with f the
  generalized active forces minus the inertial velocity terms; Pinocchio's
  ``M a + b = tau`` with ``b = C v + g``.  With lambda = 0, tyres off the
  ground and no pressures, friction, torques or end stops, the dynamic
  residual at u' = 0, a_dep = 0 is +b (rows in the manifest's speed_order).
* speeds -> v is a permutation with unit factors: V1's (vx, vy, vz, wx, wy, wz)
  is the free-flyer's local twist (reference point = design origin, V1 axes);
  every other speed is its joint's coordinate rate; gamma's axis is -z of V1.
* free-flyer q = [V1_x, V1_y, V1_z, quat(Rz(yaw) Ry(pitch) Rx(roll))].
* Joints are added depth first: Pinocchio's CRBA needs every subtree
  contiguous in v (pinocchio issue #1897) and is silently wrong otherwise.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin
from dualsteer.runtime.viewing import rotation

CYLINDERS = ("P1", "P2", "P3", "P4")
CYL_POINTS = {c: (f"{c}_barrel", f"{c}_rod") for c in CYLINDERS}   # barrel pin on A, rod pin on B
CENTRAL = ("P1", "P2")     # spatial (universal-joint) mountings when the oscillation joint exists


def tree_spec(params, oscillation=False, mutate=None):
    """Joints of the tractor tree as (joint name = our coordinate, Pinocchio joint
    model, parent body, joint point (design, world), child body); massless
    intermediate bodies (yokes) are named ``_<name>``.  ``mutate`` (for the
    sensitivity test only) names a deliberate modelling error."""
    mutate = mutate or ()
    def P(key):
        return np.asarray(params.get(f"points.{key}"), dtype=float)
    def cm(body):
        return np.asarray(params.get(f"bodies.{body}.cm"), dtype=float)
    ez = np.array([0.0, 0.0, 1.0])
    gamma_axis = ez if "gamma_axis" in mutate else -ez
    C = P("articulation")
    spec = [("V1", pin.JointModelFreeFlyer(), None, np.zeros(3), "V1")]
    # gamma: yaw of V1 relative to V2, the pin turns V2 (or the yoke) about -z of V1 at C
    if oscillation:
        spec += [("gamma", pin.JointModelRevoluteUnaligned(gamma_axis), "V1", C, "_articulation_yoke"),
                 # oscillation: about x of the (massless) yoke at C
                 ("oscillation", pin.JointModelRX(), "_articulation_yoke", C, "V2")]
    else:
        spec += [("gamma", pin.JointModelRevoluteUnaligned(gamma_axis), "V1", C, "V2")]
    spec += [
        # hubs: pins about z of V1 at the kingpins D, E
        ("delta_FL", pin.JointModelRZ(), "V1", P("kingpin_FL"), "VAL"),
        ("delta_FR", pin.JointModelRZ(), "V1", P("kingpin_FR"), "VAR"),
        # tie bar: pin about z of VAL at N
        ("tiebar", pin.JointModelRZ(), "VAL", P("tiebar_FL"), "BD"),
    ]
    # wheels: pins about y of the carrier (hub or V2) at the wheel centre = wheel mass centre
    for w, carrier in (("FL", "VAL"), ("FR", "VAR"), ("BL", "V2"), ("BR", "V2")):
        spec.append((f"spin_{w}", pin.JointModelRY(), carrier, cm(f"V{w}"), f"V{w}"))
    # cylinders: barrel on V1 at its mount; rod prismatic in the barrel along the
    # design direction barrel pin -> rod pin, slider origin at the mount.
    for c in CYLINDERS:
        a, b = (P(k) for k in CYL_POINTS[c])
        d = (b - a) / np.linalg.norm(b - a)
        if oscillation and c in CENTRAL:
            # universal joint: yaw about z of V1 (planar_frame keeps z), then pitch
            # about the yoke's y = (-d_y, d_x, 0)/h (design, V1 axes), barrel world-aligned at design
            h = np.hypot(d[0], d[1])
            spec += [(f"{c}_yaw", pin.JointModelRZ(), "V1", a, f"_{c}_yoke"),
                     (f"{c}_pitch", pin.JointModelRevoluteUnaligned(np.array([-d[1] / h, d[0] / h, 0.0])),
                      f"_{c}_yoke", a, f"{c}A")]
        else:
            spec.append((f"{c}_swing", pin.JointModelRZ(), "V1", a, f"{c}A"))
        spec.append((f"{c}_stroke", pin.JointModelPrismaticUnaligned(d), f"{c}A", a, f"{c}B"))
    return spec


def build_pinocchio(params, oscillation=False, mutate=None):
    """Pinocchio model of the tree, from the parameters only.

    Every joint frame sits at its joint's design point with world-aligned axes
    (all body frames are world-aligned in the design configuration), so a joint
    placement is a pure translation (point - parent joint point) and each body's
    inertia is (mass, cm - joint point, diag(principal moments)).  Joints are
    added depth first: Pinocchio's CRBA requires every subtree to be contiguous
    in v (pinocchio issue #1897, ``Model.check`` tests it) and otherwise returns
    a wrong M without complaint (RNEA does not care).
    """
    mutate = mutate or ()
    g = float(params.get("gravity"))
    spec = tree_spec(params, oscillation, mutate)
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -g]), np.zeros(3))
    origin = {None: np.zeros(3)}     # body -> design position of its joint frame origin
    ids = {None: 0}

    def inertia(body, at):
        if body.startswith("_"):                   # massless link (yoke)
            return pin.Inertia.Zero()
        m = float(params.get(f"bodies.{body}.mass"))
        cm = np.asarray(params.get(f"bodies.{body}.cm"), dtype=float)
        I = np.asarray(params.get(f"bodies.{body}.inertia"), dtype=float).copy()
        if "hub_Iyy" in mutate and body in ("VAL", "VAR"):
            I[1] = 0.0                             # the thesis' Table 3 value
        return pin.Inertia(m, cm - at, np.diag(I))

    def add(entry):
        jname, jmodel, parent, at, body = entry
        placement = pin.SE3(np.eye(3), at - origin[parent])
        jid = model.addJoint(ids[parent], jmodel, placement, jname)
        model.appendBodyToJoint(jid, inertia(body, at), pin.SE3.Identity())
        origin[body], ids[body] = at, jid
        for child in spec:                         # depth first
            if child[2] == body:
                add(child)

    add(spec[0])
    assert model.njoints == len(spec) + 1, "tree not connected"
    if not model.check(model.createData()):
        raise AssertionError("pinocchio model check failed (joint order)")
    return model


def pin_q(model, values):
    """Pinocchio configuration from our coordinates (dict name -> value)."""
    q = np.zeros(model.nq)
    for jid in range(1, model.njoints):
        name, j = model.names[jid], model.joints[jid]
        if name == "V1":
            R = rotation(values["V1_yaw"], values["V1_pitch"], values["V1_roll"])   # Rz Ry Rx
            q[j.idx_q:j.idx_q + 3] = [values["V1_x"], values["V1_y"], values["V1_z"]]
            q[j.idx_q + 3:j.idx_q + 7] = pin.Quaternion(R).coeffs()   # x, y, z, w
        else:
            q[j.idx_q] = values[name]
    return q


FF_SPEEDS = {"V1_vx": 0, "V1_vy": 1, "V1_vz": 2, "V1_wx": 3, "V1_wy": 4, "V1_wz": 5}


def speed_permutation(model, speed_order):
    """Index into Pinocchio's v for each of our speeds (manifest speed_order)."""
    perm = []
    for s in speed_order:
        if s in FF_SPEEDS:
            perm.append(model.joints[model.getJointId("V1")].idx_v + FF_SPEEDS[s])
        else:
            assert s.endswith("_dot"), s
            jid = model.getJointId(s[:-4])
            assert jid < model.njoints, f"no joint for speed {s}"
            assert model.joints[jid].nv == 1
            perm.append(model.joints[jid].idx_v)
    assert sorted(perm) == list(range(model.nv)), "speeds do not map one to one"
    return np.array(perm)


# ----------------------------------------------------------------------------- our model
def isolated_parameters(params, model):
    """Only inertia and gravity act: cylinder friction and viscous damping zero,
    oscillation stops (if any) off.  Pressures are zeroed in the state, tyres
    lifted and inputs zero by the caller."""
    changes = {}
    for c in CYLINDERS:
        changes[f"cylinders.{c}.friction"] = 0.0
        changes[f"cylinders.{c}.viscous"] = 0.0
    for k in ("articulation.oscillation_stop_stiffness", "articulation.oscillation_stop_damping"):
        if k in model.parameter_keys:
            changes[k] = 0.0
    return params.replace(changes)


def stroke_range(params, c, margin):
    """Stroke coordinate range with both end stops disengaged (with margin)."""
    a, b = (np.asarray(params.get(f"points.{k}"), dtype=float) for k in CYL_POINTS[c])
    L0 = np.linalg.norm(b - a)
    closed = params.get(f"cylinders.{c}.closed_length")
    stroke = params.get(f"cylinders.{c}.stroke")
    width = params.get("cylinders.stop_width")
    # piston position x = L0 + s - closed must stay in (width, stroke - width)
    return closed - L0 + width + margin, closed + stroke - L0 - width - margin


def random_state(model, params, rng):
    """Random coordinates (lifted tractor, stops free) and speeds ~ N(0, 1); the
    loop constraints are deliberately NOT satisfied (the tree is compared)."""
    idx = model.state_index
    y = np.zeros(model.n)
    vals = {}
    for name in model.state_names:
        blk = model.blocks[idx[name]]
        if blk in ("q", "q_dep"):
            if name in ("V1_x", "V1_y"):
                v = rng.normal(0, 5)
            elif name == "V1_z":
                v = rng.uniform(5.0, 10.0)               # wheels far off the ground
            elif name == "V1_yaw" or name.startswith("spin_"):
                v = rng.uniform(-np.pi, np.pi)
            elif name in ("V1_pitch", "V1_roll"):
                v = rng.uniform(-1.0, 1.0)
            elif name.endswith("_stroke"):
                v = rng.uniform(*stroke_range(params, name[:2], 2e-3))
            elif name == "oscillation":
                limit = params.get("articulation.oscillation_limit")
                v = rng.uniform(-0.8, 0.8) * limit
            elif name.endswith(("_swing", "_yaw", "_pitch")):
                v = rng.uniform(-0.4, 0.4)
            else:                                        # gamma, delta_*, tiebar
                v = rng.uniform(-0.7, 0.7)
            y[idx[name]] = vals[name] = v
        elif blk in ("u", "u_dep"):
            y[idx[name]] = vals[name] = rng.normal(0, 1.0)
        # a_dep = 0, lambda = 0 (loops cut); x: tyre deflections and pressures = 0
    return y, vals


def pinocchio_state(pmodel, model, y, perm):
    """(q, v) of Pinocchio from our state vector y."""
    values = dict(zip(model.state_names, y))
    q = pin_q(pmodel, values)
    v = np.zeros(pmodel.nv)
    v[perm] = [values[s] for s in model.manifest["speed_order"]]
    return q, v
