#!/usr/bin/python3
"""ffsi STRUCTURE participant in Python: the filament as a clamped Euler-Bernoulli beam with
large rotations (beam_model.py says which model and why).

    beam_participant.py CASE --out DIR [--backend B] [--n N] [--length L] [--origin X Y]
                        [--angle A] [--EI EI] [--EA EA] [--rhoA RA] [--dt-proposal DT]
                        [--no-implicit]

Uses only the Python code generated from proto/ (ffsi/*_pb2.py: found through
$FFSI_PROTO_PYTHON, $FFSI_BINARY_DIR/python or the usual build directories), pyzmq and numpy;
no C++ bindings. It follows docs/protocol.md exactly as the C++ participant library does:

* Handshake(N, dim=2) -> HandshakeReply (heartbeat limits, load kind) -> InterfaceDefinition,
  InterfaceState(t0), DtProposal;
* each step: InterfaceLoads + StepControl(PREDICT): restore the committed state t^n, advance
  dt/2, send InterfaceState; InterfaceLoads + StepControl(CORRECT): restore t^n again, advance
  dt, send InterfaceState; StepControl(COMMIT): accept, write if asked, answer DtProposal; stop
  when told.
* implicit coupling (docs/protocol.md, "Implicit coupling"): the Handshake announces
  `coupling.implicit` (not with --no-implicit: a case with coupling.iterations then refuses the
  beam); when the HandshakeReply says implicit_coupling, a CORRECT answer is followed either by
  InterfaceLoads stamped CORRECT + StepControl(CORRECT, iteration k): restore t^n again, advance
  dt under these loads, answer InterfaceState(t^{n+1}) stamped CORRECT; or by the COMMIT.
  StepControl.iteration != 0 outside that (an explicit run, or another stage) is refused with
  Error{fatal=false, about=COUPLER} naming the field, and the beam exits 3.
* every message received is checked (parses, version, run id, strictly increasing sequence,
  sender is the coupler, expected body / step / stage, array lengths, finite values, load kind);
  a bad one is logged and answered with Error{fatal=false} and the participant keeps waiting; a
  coupler Error (fatal or a rejection of our own message) raises CouplingError; a silent coupler
  (longer than heartbeat_timeout) raises CouplingError naming it. Exit status 3 on any failure,
  after sending Error{fatal=true} when the failure is our own.
* a Heartbeat goes out whenever nothing was sent for heartbeat_interval, while waiting and
  while computing (checked every 64 sub-steps).

Geometry and material come from the case's `shell` section (2D `beam`, `material` or
`nondimensional`, `resolution` = number of particles); flags override them (a case without a
shell section, like the stand-in test cases, needs --length/--n/--EI/--EA/--rhoA).
Loads: PER_AREA (Pa; in 2D N/m per unit depth) are multiplied by the particle area h;
PER_PARTICLE are forces in N (per unit depth) as they are.

Writes into DIR: beam.csv (t, tip x, tip y, tip rotation at every write_output), beam_final.csv
(final node positions), beam_momentum.json (momentum of the beam, impulse of the loads and of
the clamp reaction, correctors run, whether the run coupled implicitly), and logs to stderr.
"""

import argparse
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


def _find_protos():
    cands = []
    if os.environ.get("FFSI_PROTO_PYTHON"):
        cands.append(os.environ["FFSI_PROTO_PYTHON"])
    if os.environ.get("FFSI_BINARY_DIR"):
        cands.append(os.path.join(os.environ["FFSI_BINARY_DIR"], "python"))
    root = os.path.dirname(os.path.dirname(HERE))
    for b in ("build", "build-pybeam", "build-full", "build-coupling"):
        cands.append(os.path.join(root, b, "python"))
    for c in cands:
        if os.path.exists(os.path.join(c, "ffsi", "coupling_pb2.py")):
            sys.path.insert(0, c)
            return c
    raise SystemExit("beam: generated protobuf modules (ffsi/coupling_pb2.py) not found; build "
                     "target ffsi_proto_python and set FFSI_PROTO_PYTHON=BUILD/python")


_find_protos()

import numpy as np  # noqa: E402
import zmq  # noqa: E402
from google.protobuf import text_format  # noqa: E402
from google.protobuf.message import DecodeError  # noqa: E402

from ffsi import case_pb2, coupling_pb2 as pb  # noqa: E402

from beam_model import Beam, section_from_case  # noqa: E402

PROGRAM = "ffsi-python-beam 0.1"
VERSION = pb.PROTOCOL_VERSION_CURRENT
STAGE_NAME = {pb.SETUP: "SETUP", pb.PREDICT: "PREDICT", pb.CORRECT: "CORRECT", pb.COMMIT: "COMMIT"}


class CouplingError(RuntimeError):
    pass


def log(msg):
    sys.stderr.write("structure: %s\n" % msg)
    sys.stderr.flush()


# ---- message checks (the same rules and wording as libffsi/coupling/src/messages.cpp) --------
def decode(data, run_id, last_seq):
    """Returns (envelope, None) or (None, reason)."""
    e = pb.Envelope()
    try:
        e.ParseFromString(data)
    except (DecodeError, Exception):
        return None, "malformed message: %d bytes do not parse as an Envelope" % len(data)
    if e.protocol_version != VERSION:
        return None, "protocol version %d, this side speaks %d" % (e.protocol_version, VERSION)
    if e.run_id != run_id:
        return None, "run id '%s' is not this run's '%s'" % (e.run_id, run_id)
    if e.WhichOneof("body") is None:
        return None, "message has no body"
    if e.sequence <= last_seq:
        return None, "sequence %d not after %d (replayed or reordered message)" % (e.sequence,
                                                                                   last_seq)
    return e, None


def _length(what, got, want):
    if got != want:
        return "%s has %d values, expected %d" % (what, got, want)
    return None


def _finite(what, values):
    a = np.asarray(values, dtype=float)
    bad = np.flatnonzero(~np.isfinite(a))
    return "%s[%d] is not finite" % (what, bad[0]) if bad.size else None


def check_loads(l, n, dim, kind):
    if l.kind != kind:
        return "interface_loads.kind is %s, the run uses %s" % (pb.LoadKind.Name(l.kind),
                                                              pb.LoadKind.Name(kind))
    return _length("interface_loads.force", len(l.force), n * dim) or _finite(
        "interface_loads.force", l.force)


# ---- security (docs/security.md) ---------------------------------------------------------
_Z85 = set("0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#")
NEED_KEYS = ("generate keys with `ffsi-keygen DIR` and set coupling.key_dir in the case or "
             "FFSI_KEY_DIR in the environment (docs/security.md)")


def _key_field(text, name):
    for line in text.split("\n"):
        if line.strip().startswith(name):
            q = line.split('"')
            if len(q) >= 3:
                return q[1]
    return ""


def read_key_file(path, need_secret):
    """(public, secret) Z85 keys from a file ffsi-keygen wrote, with the C++ reader's checks
    (libffsi/coupling security.cpp): a small regular file, a secret readable by nobody else."""
    try:
        st = os.stat(path)
    except OSError as err:
        raise ValueError("key file %s: %s; %s" % (path, err.strerror, NEED_KEYS))
    import stat as _stat
    if not _stat.S_ISREG(st.st_mode) or st.st_size > 4096:
        raise ValueError("key file %s: not a small regular file" % path)
    if need_secret and st.st_mode & 0o077:
        raise ValueError("key file %s holds a secret key but is readable by others: chmod 600 it"
                         % path)
    text = open(path).read()
    pub, sec = _key_field(text, "public-key"), _key_field(text, "secret-key")
    valid = lambda k: len(k) == 40 and set(k) <= _Z85  # noqa: E731
    if not valid(pub):
        raise ValueError('key file %s: no valid public-key = "<40 Z85 characters>" line' % path)
    if need_secret and not valid(sec):
        raise ValueError('key file %s: no valid secret-key = "<40 Z85 characters>" line' % path)
    return pub, (sec if need_secret else "")


def is_loopback_tcp(endpoint):
    if not endpoint.startswith("tcp://"):
        return False
    rest = endpoint[6:].split(";")[-1]
    host = rest.rsplit(":", 1)[0] if ":" in rest else rest
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    return host in ("localhost", "::1") or host.startswith("127.")


def curve_keys(case, endpoint):
    """CURVE keys (server public, own public, own secret) for the structure, or None: the same
    rule as the C++ participants. CURVE on every tcp:// endpoint when a key directory is given
    (FFSI_KEY_DIR, else coupling.key_dir); a non-loopback tcp:// endpoint without one is refused;
    ipc:// never uses CURVE."""
    if not endpoint.startswith("tcp://"):
        return None
    kdir = os.environ.get("FFSI_KEY_DIR") or case.coupling.key_dir
    if not kdir:
        if not is_loopback_tcp(endpoint):
            raise ValueError("structure: endpoint '%s' is not loopback and no CURVE keys are "
                             "configured: refusing to run unauthenticated and unencrypted over "
                             "the network; %s" % (endpoint, NEED_KEYS))
        return None
    if not zmq.has("curve"):
        raise ValueError("structure: CURVE is required but this libzmq has no CURVE support")
    own_pub, own_sec = read_key_file(os.path.join(kdir, "structure.key"), True)
    server, _ = read_key_file(os.path.join(kdir, "coupler.pub"), False)
    return server, own_pub, own_sec


# ---- the participant ---------------------------------------------------------------------
class Participant:
    def __init__(self, endpoint, run_id, connect_timeout=30.0, curve=None):
        if not run_id:
            raise ValueError("no run id: set coupling.run_id in the case or FFSI_RUN_ID")
        self.endpoint, self.run_id = endpoint, run_id
        self.connect_timeout = connect_timeout
        self.ctx = zmq.Context.instance()
        self.sock = self.ctx.socket(zmq.DEALER)
        self.sock.setsockopt(zmq.LINGER, 2000)
        self.sock.setsockopt(zmq.MAXMSGSIZE, 1 << 30)
        if curve:
            server, pub, sec = curve
            self.sock.curve_serverkey = server.encode("ascii")
            self.sock.curve_publickey = pub.encode("ascii")
            self.sock.curve_secretkey = sec.encode("ascii")
        try:
            self.sock.connect(endpoint)
        except zmq.ZMQError as err:
            raise CouplingError("structure: cannot connect to coupler at '%s': %s" % (endpoint,
                                                                                      err))
        self.seq = 0
        self.last_seq = 0
        self.step, self.stage = 0, pb.SETUP
        self.hb_interval, self.hb_timeout = 0.1, 2.0
        self.load_kind = pb.PER_AREA
        self.implicit = False  # HandshakeReply.implicit_coupling
        self.started = self.last_sent = self.last_heard = time.monotonic()
        self.rejected = 0

    def send(self, fill, step=None, stage=None, dontwait=False):
        e = pb.Envelope()
        fill(e)
        self.seq += 1
        e.protocol_version = VERSION
        e.run_id = self.run_id
        e.step = self.step if step is None else step
        e.stage = self.stage if stage is None else stage
        e.sender = pb.STRUCTURE
        e.sequence = self.seq
        try:
            self.sock.send(e.SerializeToString(), zmq.NOBLOCK if dontwait else 0)
        except zmq.Again:
            pass
        self.last_sent = time.monotonic()

    def heartbeat_if_due(self):
        if time.monotonic() - self.last_sent >= self.hb_interval:
            wall = time.monotonic() - self.started
            self.send(lambda e: e.heartbeat.SetInParent() or setattr(e.heartbeat, "wall_time",
                                                                     wall), dontwait=True)

    def reject(self, reason):
        self.rejected += 1
        log("rejected a message: %s" % reason)
        def fill(e):
            e.error.reason = reason
            e.error.about = pb.COUPLER  # the refused sender
        self.send(fill, dontwait=True)

    def receive(self, timeout, waiting_for):
        while True:
            silent = time.monotonic() - self.last_heard
            if silent > timeout:
                raise CouplingError(
                    "structure: coupler silent for %.3f s (limit %.3f s) while waiting for %s: "
                    "the coupler died, hung or is unreachable at %s" % (silent, timeout,
                                                                        waiting_for,
                                                                        self.endpoint))
            self.heartbeat_if_due()
            wait = min(self.hb_interval, timeout - silent)
            if not self.sock.poll(max(1, int(wait * 1000)), zmq.POLLIN):
                continue
            try:
                data = self.sock.recv(zmq.NOBLOCK)
            except zmq.Again:
                continue
            e, bad = decode(data, self.run_id, self.last_seq)
            if e is not None:
                self.last_seq = e.sequence
                if e.sender != pb.COUPLER:
                    bad = ("sender is %s, only the coupler talks to participants" %
                           pb.Role.Name(e.sender).lower())
            if bad:
                self.reject(bad)
                continue
            self.last_heard = time.monotonic()
            body = e.WhichOneof("body")
            if body == "heartbeat":
                continue
            if body == "error":
                raise CouplingError("structure: coupler %s: %s" % (
                    "ended the run" if e.error.fatal else "rejected our message", e.error.reason))
            return e

    def receive_expected(self, body, step, stage, alt=None):
        """The next message: `body` at (step, stage) or, when given, alt = (body, stage) of the
        same step (implicit coupling: after a CORRECT, the COMMIT or another CORRECT)."""
        wanted = [(body, stage)] + ([alt] if alt else [])
        while True:
            e = self.receive(self.hb_timeout, body)
            got = e.WhichOneof("body")
            if e.step != step or (got, e.stage) not in wanted:
                self.reject("out of order: expected %s at step %d stage %s%s, got %s at step %d "
                            "stage %s" % (body, step, STAGE_NAME[stage],
                                          " (or %s at stage %s)" % (alt[0], STAGE_NAME[alt[1]])
                                          if alt else "", got, e.step,
                                          STAGE_NAME.get(e.stage, "UNKNOWN-STAGE")))
                continue
            return e

    def initialize(self, n, dim, definition, state0, dt_proposal, implicit=True):
        def hs(e):
            h = e.handshake
            h.role = pb.STRUCTURE
            h.protocol_version = VERSION
            h.run_id = self.run_id
            h.capabilities.extend(["loads.per_area", "loads.pairwise"] +
                                  (["coupling.implicit"] if implicit else []))
            h.interface_count = n
            h.dimension = dim
            h.program = PROGRAM
        self.n, self.dim = n, dim
        self.send(hs, 0, pb.SETUP)
        self.last_heard = time.monotonic()
        r = self.receive(self.connect_timeout, "the handshake reply")
        if r.WhichOneof("body") != "handshake_reply":
            raise CouplingError("structure: expected handshake_reply, got %s" %
                                r.WhichOneof("body"))
        rep = r.handshake_reply
        if not rep.accepted:
            raise CouplingError("structure: coupler refused the handshake: " + rep.reason)
        if rep.heartbeat_interval > 0:
            self.hb_interval = rep.heartbeat_interval
        if rep.heartbeat_timeout > 0:
            self.hb_timeout = rep.heartbeat_timeout
        self.load_kind = rep.load_kind
        self.implicit = rep.implicit_coupling
        self.send(lambda e: e.interface_definition.CopyFrom(definition), 0, pb.SETUP)
        self.send(lambda e: e.interface_state.CopyFrom(state0), 0, pb.SETUP)
        self.send(lambda e: setattr(e.dt_proposal, "dt", dt_proposal), 0, pb.SETUP)

    def next(self):
        """Waits for the next stage; returns (stage, step, step_control, loads or None)."""
        if self.stage in (pb.SETUP, pb.COMMIT):
            step, stage = self.step + 1, pb.PREDICT
        else:
            step, stage = self.step, (pb.CORRECT if self.stage == pb.PREDICT else pb.COMMIT)
        loads = sc = None
        if stage == pb.COMMIT and self.implicit:
            # After a CORRECT: the COMMIT's order, or loads stamped CORRECT (another iteration).
            e = self.receive_expected("step_control", step, pb.COMMIT,
                                      ("interface_loads", pb.CORRECT))
            if e.HasField("interface_loads"):
                stage, loads = pb.CORRECT, e.interface_loads
            else:
                sc = e.step_control
        elif stage != pb.COMMIT:
            loads = self.receive_expected("interface_loads", step, stage).interface_loads
        if loads is not None:
            bad = check_loads(loads, self.n, self.dim, self.load_kind)
            if bad:
                raise CouplingError("structure: invalid interface loads: " + bad)
        if sc is None:
            sc = self.receive_expected("step_control", step, stage).step_control
        if not (sc.dt > 0 and math.isfinite(sc.dt)):
            raise CouplingError("structure: step_control.dt = %r is not a positive step" % sc.dt)
        if sc.iteration != 0 and (stage != pb.CORRECT or not self.implicit):
            why = "step_control.iteration = %d in a %s order%s" % (
                sc.iteration, STAGE_NAME[stage], "" if self.implicit else
                " of an explicitly coupled run")
            self.reject(why)
            raise CouplingError("structure: " + why)
        if sc.abandon_step:  # sent only to participants announcing coupling.abandon_step
            why = "step_control.abandon_step without the coupling.abandon_step capability"
            self.reject(why)
            raise CouplingError("structure: " + why)
        self.step, self.stage = step, stage
        return stage, step, sc, loads

    def send_state(self, s):
        self.send(lambda e: e.interface_state.CopyFrom(s))

    def committed(self, dt_proposal):
        self.send(lambda e: setattr(e.dt_proposal, "dt", dt_proposal), self.step, pb.COMMIT)

    def abort(self, reason):
        def fill(e):
            e.error.fatal = True
            e.error.reason = "structure failed: " + reason
            e.error.about = pb.STRUCTURE
        try:
            self.send(fill, dontwait=True)
        except zmq.ZMQError:
            pass

    def close(self):
        self.sock.close()


# ---- configuration -----------------------------------------------------------------------
def failed(p, err):
    """Exit status 3 after a failure of a participant's run. A CouplingError comes from the
    coupler or the link: log it and close. Any other error is our own: tell the coupler first."""
    if isinstance(err, CouplingError):
        log(str(err))
    else:
        log("failed: %r" % err)
        if p is not None:
            p.abort(repr(err))
    if p is not None:
        p.close()
    return 3


def connect_endpoint(case):
    ep = os.environ.get("FFSI_COUPLING_ENDPOINT", "")
    if ep:
        return ep
    c = case.coupling
    if c.endpoint:
        return c.endpoint
    if c.transport == c.TCP:
        return "tcp://%s:%d" % (c.tcp_host, c.tcp_port)
    return "ipc://" + (c.ipc_path or "/tmp/ffsi-%s.sock" % case.name)


def load_case(path):
    case = case_pb2.Case()
    with open(path) as f:
        text_format.Parse(f.read(), case)
    return case


def build_beam(case, a):
    if case.dimension not in (0, 2):
        raise ValueError("the Python beam is 2D only; the case has dimension %d" %
                         case.dimension)
    p = {}
    if case.HasField("shell"):
        s = case.shell
        if not s.HasField("beam"):
            raise ValueError("shell: a 2D shell needs a `beam`")
        if s.beam.root_support != s.CLAMPED:
            raise ValueError("shell.beam.root_support: the Python beam supports CLAMPED only")
        p.update(section_from_case(case))
        p.update(length=s.beam.length, n=int(round(case.resolution)),
                 origin=tuple(s.beam.origin) or (0.0, 0.0), angle=s.beam.angle, cfl=s.cfl)
    for k in ("n", "length", "EI", "EA", "rhoA", "angle", "thickness"):
        if getattr(a, k) is not None:
            p[k] = getattr(a, k)
    if a.origin is not None:
        p["origin"] = tuple(a.origin)
    missing = [k for k in ("n", "length", "EI", "EA", "rhoA") if k not in p]
    if missing:
        raise ValueError("no shell section in the case and no --%s given" % " --".join(missing))
    g = list(case.gravity)[:2] + [0.0] * (2 - len(list(case.gravity)[:2]))
    beam = Beam(p["length"], p["n"], p["EI"], p["EA"], p["rhoA"], origin=p.get("origin",
                (0.0, 0.0)), angle=p.get("angle", 0.0), gravity=g, cfl=p.get("cfl", 0.5))
    thickness = p.get("thickness", math.sqrt(12 * p["EI"] / p["EA"]))
    return beam, thickness


def interface_state(pos, vel, nrm, t):
    """InterfaceState at time t from (n, dim) arrays of positions, velocities and unit normals."""
    s = pb.InterfaceState()
    s.time = t
    s.position.extend(pos.ravel().tolist())
    s.velocity.extend(vel.ravel().tolist())
    s.normal.extend(nrm.ravel().tolist())
    return s


def state_message(beam, x, v, t):
    return interface_state(*beam.particles(x, v), t)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("case")
    ap.add_argument("--out", default=".")
    ap.add_argument("--backend", default="cpu", help="ignored (CPU only)")
    ap.add_argument("--n", type=int, help="number of interface particles (= segments)")
    ap.add_argument("--length", type=float)
    ap.add_argument("--origin", type=float, nargs=2)
    ap.add_argument("--angle", type=float)
    ap.add_argument("--EI", type=float, help="bending stiffness, N m^2 (per unit depth)")
    ap.add_argument("--EA", type=float, help="axial stiffness, N (per unit depth)")
    ap.add_argument("--rhoA", type=float, help="mass per length, kg/m (per unit depth)")
    ap.add_argument("--thickness", type=float, help="d sent in the interface definition")
    ap.add_argument("--dt-proposal", type=float,
                    help="coupled dt proposal, s (default: first period / 100)")
    ap.add_argument("--no-implicit", action="store_true",
                    help="do not announce coupling.implicit (a case that iterates refuses it)")
    a = ap.parse_args(argv)

    try:
        case = load_case(a.case)
        beam, thickness = build_beam(case, a)
    except Exception as err:  # bad input: no coupler contact yet
        log("%s: %s" % (a.case, err))
        return 2
    os.makedirs(a.out, exist_ok=True)
    dt_prop = a.dt_proposal or 2 * math.pi / beam.first_frequency() / 100.0
    n, dim = beam.n, 2
    run_id = os.environ.get("FFSI_RUN_ID") or case.coupling.run_id
    endpoint = connect_endpoint(case)
    try:
        curve = curve_keys(case, endpoint)
    except ValueError as err:  # bad input: no coupler contact yet
        log(str(err))
        return 2
    log("%d particles, L=%g EI=%g EA=%g rhoA=%g, sub-step %.4g s, omega1=%.6g rad/s, %s" % (
        n, beam.L, beam.EI, beam.EA, beam.rhoA, beam.dt_stable, beam.first_frequency(),
        endpoint))

    d = pb.InterfaceDefinition()
    d.reference_position.extend(beam.reference_particles().ravel().tolist())
    d.area.extend([beam.h] * n)
    d.thickness.extend([thickness] * n)
    d.id.extend(range(n))

    p = None
    try:
        p = Participant(endpoint, run_id, case.coupling.connect_timeout or 30.0, curve)
        if curve:
            log("CURVE on (%s, keys from %s)" % (endpoint, os.environ.get("FFSI_KEY_DIR") or
                                                 case.coupling.key_dir))
        xc, vc = beam.x.copy(), beam.v.copy()  # committed state t^n
        x, v = xc, vc
        I_load_c = np.zeros(2)
        I_reac_c = np.zeros(2)
        I_load = I_reac = None
        p.initialize(n, dim, d, state_message(beam, xc, vc, 0.0), dt_prop,
                     implicit=not a.no_implicit)
        csv = open(os.path.join(a.out, "beam.csv"), "w")
        csv.write("time,tip_x,tip_y,tip_angle\n")
        substeps = correctors = 0
        while True:
            stage, step, sc, loads = p.next()
            if stage == pb.COMMIT:
                xc, vc = x, v
                if I_load is not None:
                    I_load_c, I_reac_c = I_load, I_reac
                t = sc.time + sc.dt
                if sc.write_output:
                    e = xc[-1] - xc[-2]
                    csv.write("%.17g,%.17g,%.17g,%.17g\n" % (t, xc[-1, 0], xc[-1, 1],
                                                            math.atan2(e[1], e[0])))
                    csv.flush()
                p.committed(dt_prop)
                if sc.stop:
                    log("stop at t=%g after %d steps (%s), %d sub-steps" % (
                        t, step, sc.stop_reason, substeps))
                    break
                continue
            # PREDICT or CORRECT (each iteration of an implicit one): restart from the committed
            # state t^n; the answer of the last CORRECT before the COMMIT is what commits.
            tau = 0.5 * sc.dt if stage == pb.PREDICT else sc.dt
            fp = np.asarray(loads.force, dtype=float).reshape(n, dim)
            if p.load_kind == pb.PER_AREA:
                fp = fp * beam.h  # Pa (N/m per unit depth in 2D) x area -> N
            x, v, reac, ns = beam.advance(xc, vc, tau, beam.particle_forces_to_nodes(fp),
                                          tick=p.heartbeat_if_due)
            substeps += ns
            if stage == pb.CORRECT:
                correctors += 1
                I_load = I_load_c + tau * fp.sum(axis=0)
                I_reac = I_reac_c + reac
            p.send_state(state_message(beam, x, v, sc.time + tau))
        csv.close()
        np.savetxt(os.path.join(a.out, "beam_final.csv"), xc[1:], delimiter=",",
                   header="x,y (nodes s = 0..L)", comments="")
        P = beam.momentum(vc)
        with open(os.path.join(a.out, "beam_momentum.json"), "w") as f:
            json.dump({"momentum": P.tolist(), "load_impulse": I_load_c.tolist(),
                       "reaction_impulse": I_reac_c.tolist(),
                       "balance_error": (P - I_load_c - I_reac_c).tolist(),
                       "rejected_messages": p.rejected, "substeps": substeps,
                       "correctors": correctors, "implicit": p.implicit}, f, indent=1)
        p.close()
        return 0
    except Exception as err:
        return failed(p, err)


if __name__ == "__main__":
    sys.exit(main())
