#!/usr/bin/python3
"""A STRUCTURE participant for ffsi: a rigid flat plate on a spring (docs/replace-structure.md).

    spring_body.py CASE --out DIR [--mass M] [--frequency F] [--misbehave KIND]

The plate lies where the case's shell.beam lies (origin, angle, length; `resolution`
particles) and moves only across the x axis: M y'' = -K y + F_y, K = M (2 pi F)^2, F_y the total
y load of the fluid; the x load goes into the support. Each stage is integrated exactly from
the committed state with the stage's loads held constant, so it proposes dt = +infinity.
Needs pyzmq and the Python modules protoc generates from proto/ffsi/*.proto, found through
$FFSI_PROTO_PYTHON. Writes DIR/body.csv: one row per committed step (the loads it was integrated
under, the PREDICT loads, the number of correctors). Coupled implicitly (a case with
coupling.iterations; it announces coupling.implicit) a CORRECT answer may be followed by loads
for another CORRECT: it restarts from t^n again, as every stage does.
--misbehave handshake-version | late-version | short-array | silence breaks the contract on
purpose (version 2 in the Handshake / in the state of step 3; one particle short in the state
of step 3; no message for 2 heartbeat limits + 1 s at step 3), to see the run end with the
reason.
"""
import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.environ.get("FFSI_PROTO_PYTHON", "."))
import zmq  # noqa: E402
from google.protobuf import text_format  # noqa: E402

from ffsi import case_pb2, coupling_pb2 as pb  # noqa: E402

PROGRAM = "spring-body 1.0"


class CouplingError(RuntimeError):
    pass


class Link:
    """Protocol v1 as docs/protocol.md gives it: stamps, checks, heartbeats."""

    def __init__(self, endpoint, run_id):
        self.sock = zmq.Context.instance().socket(zmq.DEALER)
        self.sock.setsockopt(zmq.LINGER, 2000)  # the last answer still leaves after close()
        self.sock.connect(endpoint)
        self.run_id = run_id
        self.seq = self.last_seq = 0
        self.hb_interval, self.hb_timeout = 0.1, 30.0  # until the HandshakeReply
        self.last_sent = self.last_heard = time.monotonic()

    def send(self, step, stage, fill, version=pb.PROTOCOL_VERSION_CURRENT):
        e = pb.Envelope(protocol_version=version, run_id=self.run_id, step=step, stage=stage,
                        sender=pb.STRUCTURE, sequence=self.seq + 1)
        fill(e)
        self.seq += 1
        self.sock.send(e.SerializeToString())
        self.last_sent = time.monotonic()

    def receive(self, step, stage):
        """The next message from the coupler other than a Heartbeat."""
        while True:
            if time.monotonic() - self.last_sent >= self.hb_interval:
                self.send(step, stage, lambda e: e.heartbeat.SetInParent())
            if not self.sock.poll(int(self.hb_interval * 500)):
                if time.monotonic() - self.last_heard > self.hb_timeout:
                    raise CouplingError("coupler silent for more than %g s" % self.hb_timeout)
                continue
            e = pb.Envelope()
            e.ParseFromString(self.sock.recv())
            why = ("protocol version %d" % e.protocol_version if e.protocol_version != 1 else
                   "run id '%s'" % e.run_id if e.run_id != self.run_id else
                   "sequence %d not after %d" % (e.sequence, self.last_seq)
                   if e.sequence <= self.last_seq else None)
            if why:  # refuse it and wait for a valid one
                self.refuse(step, stage, why)
                continue
            self.last_seq, self.last_heard = e.sequence, time.monotonic()
            if e.HasField("error"):
                raise CouplingError("coupler %s: %s" % (
                    "ended the run" if e.error.fatal else "refused our message", e.error.reason))
            if not e.HasField("heartbeat"):
                return e

    def refuse(self, step, stage, why):
        """Error fatal=false about the coupler's message: the coupler ends the run, naming it."""
        self.send(step, stage, lambda r: (setattr(r.error, "reason", why),
                                          setattr(r.error, "about", pb.COUPLER)))

    def expect(self, step, *wanted):
        """The next message, one of `wanted`: (body, stage) pairs of this step."""
        e = self.receive(step, wanted[0][1])
        if e.step != step or (e.WhichOneof("body"), e.stage) not in wanted:
            raise CouplingError("expected %s of step %d, got %s of step %d %s" % (
                " or ".join("%s %s" % (b, pb.Stage.Name(s)) for b, s in wanted), step,
                e.WhichOneof("body"), e.step, pb.Stage.Name(e.stage)))
        return e


def plate(case):
    """Reference positions, normal and area per particle of the case's 2D beam, as a plate."""
    beam, n = case.shell.beam, int(round(case.resolution))
    h, (x0, y0), a = beam.length / n, list(beam.origin) or [0.0, 0.0], beam.angle
    ref = [(x0 + (i + 0.5) * h * math.cos(a), y0 + (i + 0.5) * h * math.sin(a)) for i in range(n)]
    return ref, (-math.sin(a), math.cos(a)), h


def advance(y, v, w, force_over_k, tau):
    """Exact solution of y'' = -w^2 (y - force_over_k) over tau from (y, v)."""
    c, s, d = math.cos(w * tau), math.sin(w * tau), y - force_over_k
    return force_over_k + d * c + v / w * s, -d * w * s + v * c


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("case")
    ap.add_argument("--out", required=True)
    ap.add_argument("--backend", help="ignored: accepted like the other participants")
    ap.add_argument("--mass", type=float, default=1.5, help="kg per unit depth")
    ap.add_argument("--frequency", type=float, default=0.5, help="natural frequency, Hz")
    ap.add_argument("--misbehave", choices=["handshake-version", "late-version", "short-array",
                                            "silence"])
    a = ap.parse_args()
    case = text_format.Parse(open(a.case).read(), case_pb2.Case())
    ref, normal, area = plate(case)
    n, w, bad = len(ref), 2 * math.pi * a.frequency, a.misbehave
    link = Link(os.environ["FFSI_COUPLING_ENDPOINT"], os.environ["FFSI_RUN_ID"])
    os.makedirs(a.out, exist_ok=True)
    out = open(os.path.join(a.out, "body.csv"), "w")
    out.write("step,time,dt,y,v,load_x,load_y,predict_x,predict_y,correctors\n")

    def state(t, y, v, short=False):
        s = pb.InterfaceState(time=t)
        for x, z in ref[:n - 1] if short else ref:
            s.position.extend([x, z + y])
        s.velocity.extend([0.0, v] * n)
        s.normal.extend(list(normal) * n)
        return lambda e: e.interface_state.CopyFrom(s)

    def hello(e):
        e.handshake.CopyFrom(pb.Handshake(
            role=pb.STRUCTURE, protocol_version=2 if bad == "handshake-version" else 1,
            run_id=link.run_id, interface_count=n, dimension=2, program=PROGRAM,
            capabilities=["coupling.implicit"]))

    try:
        link.send(0, pb.SETUP, hello, version=2 if bad == "handshake-version" else 1)
        reply = link.expect(0, ("handshake_reply", pb.SETUP)).handshake_reply
        if not reply.accepted:
            raise CouplingError("coupler refused the handshake: " + reply.reason)
        link.hb_interval, link.hb_timeout = reply.heartbeat_interval, reply.heartbeat_timeout
        per_area, implicit = reply.load_kind == pb.PER_AREA, reply.implicit_coupling
        link.send(0, pb.SETUP, lambda e: e.interface_definition.CopyFrom(pb.InterfaceDefinition(
            reference_position=[c for p in ref for c in p], area=[area] * n,
            thickness=[0.01 * area] * n, id=range(n),
            mass_per_area=[a.mass / (n * area)] * n)))
        link.send(0, pb.SETUP, state(0.0, 0.0, 0.0))
        link.send(0, pb.SETUP, lambda e: setattr(e.dt_proposal, "dt", math.inf))
        y = v = 0.0  # committed state t^n
        step, stage, k = 1, pb.PREDICT, 0
        while True:
            # After a CORRECT answer: the COMMIT or, coupled implicitly, loads for another CORRECT.
            wanted = ([("interface_loads", stage)] if stage != pb.COMMIT else
                      [("step_control", pb.COMMIT)] + [("interface_loads", pb.CORRECT)] * implicit)
            e = link.expect(step, *wanted)
            if e.HasField("step_control"):  # COMMIT
                if e.step_control.abandon_step:  # only for coupling.abandon_step, not announced
                    why = "step_control.abandon_step without the coupling.abandon_step capability"
                    link.refuse(step, pb.COMMIT, why)
                    raise CouplingError(why)
                order, y, v = e.step_control, y1, v1
                if not (math.isfinite(y) and math.isfinite(v)):
                    raise RuntimeError("the plate's motion is not finite at step %d" % step)
                out.write("%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n" % (
                    step, order.time + order.dt, order.dt, y, v, fx, fy, px, py, k))
                link.send(step, pb.COMMIT, lambda e: setattr(e.dt_proposal, "dt", math.inf))
                if order.stop:
                    print("structure: stopped at step %d: %s" % (step, order.stop_reason),
                          file=sys.stderr)
                    return 0
                step, stage, k = step + 1, pb.PREDICT, 0
                continue
            stage, loads = e.stage, e.interface_loads
            order = link.expect(step, ("step_control", stage)).step_control
            if order.iteration and not (implicit and stage == pb.CORRECT):
                why = "step_control.iteration = %d in a %s order%s" % (
                    order.iteration, pb.Stage.Name(stage), "" if implicit else
                    " of an explicitly coupled run")
                link.refuse(step, stage, why)
                raise CouplingError(why)
            if len(loads.force) != 2 * n:
                raise CouplingError("interface_loads.force has %d values, expected %d" %
                                    (len(loads.force), 2 * n))
            scale = area if per_area else 1.0
            fx, fy = (sum(loads.force[c::2]) * scale for c in (0, 1))
            tau = order.dt / 2 if stage == pb.PREDICT else order.dt
            y1, v1 = advance(y, v, w, fy / (a.mass * w * w), tau)  # restored: from t^n
            if step == 3 and stage == pb.PREDICT and bad == "silence":
                time.sleep(2 * link.hb_timeout + 1)
            version = 2 if step == 3 and bad == "late-version" else 1
            short = step == 3 and bad == "short-array"
            link.send(step, stage, state(order.time + tau, y1, v1, short), version)
            if stage == pb.PREDICT:
                px, py, stage = fx, fy, pb.CORRECT
            else:
                stage, k = pb.COMMIT, k + 1
    except CouplingError as err:
        print("structure: %s" % err, file=sys.stderr)
        return 3
    except Exception as err:  # our own failure: tell the coupler, then exit nonzero
        link.send(0, pb.SETUP, lambda e: (setattr(e.error, "fatal", True), setattr(
            e.error, "reason", "spring body failed: %r" % err), setattr(e.error, "about",
                                                                       pb.STRUCTURE)))
        print("structure: failed: %r" % err, file=sys.stderr)
        return 3
    finally:
        out.close()
        link.sock.close()


if __name__ == "__main__":
    sys.exit(main())
