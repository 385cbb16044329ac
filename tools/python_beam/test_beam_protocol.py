#!/usr/bin/python3
"""Coupled test (ctest label coupled): the Python beam against a scripted coupler (a ZeroMQ
ROUTER in this test) that sends bad messages. Like the C++ participant, the beam must answer
each with Error{fatal=false, reason} and keep running: malformed bytes, wrong run id, wrong
protocol version, replayed sequence, a message from a non-coupler sender, the wrong body for
the stage; then it must still complete a step (PREDICT/CORRECT restart from the committed state:
the two states differ only by the step length), and a fatal Error makes it exit 3.
A silent coupler makes it exit 3 within the heartbeat timeout (second test).
Implicit coupling (HandshakeReply.implicit_coupling): two CORRECT iterations with different
loads; the second answer must equal, bit for bit, a fresh beam's first CORRECT under those loads
(each iteration restarts from t^n), and the step committed after them must be the last one (the
next PREDICT equals the fresh beam's). StepControl.iteration = 1 in an explicitly coupled run,
or in a PREDICT order, is refused with an Error naming the field and the beam exits 3.
"""
import os
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
B = os.environ.get("FFSI_BINARY_DIR") or os.path.join(HERE, "..", "..", "build")
sys.path.insert(0, os.path.join(B, "python"))
import zmq  # noqa: E402
from ffsi import coupling_pb2 as pb  # noqa: E402

RUN = "proto-test"
CASE = """name: "proto" dimension: 2 resolution: 8 end_time: 1
shell { material { density: 100 youngs_modulus: 1e6 thickness: 0.01 }
        beam { length: 0.1 origin: [0, 0] } }
coupling { run_id: "%s" heartbeat_interval: 0.05 heartbeat_timeout: 0.6 connect_timeout: 5 }
""" % RUN


class FakeCoupler:
    def __init__(self, tmp):
        self.ctx = zmq.Context()
        self.sock = self.ctx.socket(zmq.ROUTER)
        self.ep = "ipc://" + os.path.join(tmp, "c.sock")
        self.sock.bind(self.ep)
        self.seq = 0
        self.peer = None

    def recv(self, skip_heartbeats=True, timeout=5.0):
        end = time.time() + timeout
        while time.time() < end:
            if not self.sock.poll(100):
                continue
            self.peer, data = self.sock.recv_multipart()
            e = pb.Envelope()
            e.ParseFromString(data)
            if skip_heartbeats and e.HasField("heartbeat"):
                continue
            return e
        raise AssertionError("no message from the beam in %g s" % timeout)

    def send_raw(self, data):
        self.sock.send_multipart([self.peer, data])

    def send(self, fill, step, stage, run_id=RUN, version=1, sender=pb.COUPLER, seq=None):
        e = pb.Envelope()
        fill(e)
        self.seq += 1
        e.protocol_version, e.run_id, e.step, e.stage = version, run_id, step, stage
        e.sender, e.sequence = sender, self.seq if seq is None else seq
        self.send_raw(e.SerializeToString())


def start_beam(tmp, ep):
    with open(os.path.join(tmp, "p.case"), "w") as f:
        f.write(CASE)
    env = dict(os.environ, FFSI_COUPLING_ENDPOINT=ep, FFSI_PROTO_PYTHON=os.path.join(B, "python"))
    env.pop("FFSI_RUN_ID", None)
    return subprocess.Popen(["/usr/bin/python3", os.path.join(HERE, "beam_participant.py"),
                             os.path.join(tmp, "p.case"), "--out", tmp], env=env,
                            stderr=subprocess.PIPE, text=True)


def setup(c, implicit=False):
    h = c.recv()
    assert h.HasField("handshake") and h.handshake.interface_count == 8, h
    assert "coupling.implicit" in h.handshake.capabilities, h

    def reply(e):
        r = e.handshake_reply
        r.accepted, r.heartbeat_interval, r.heartbeat_timeout = True, 0.05, 0.6
        r.load_kind = pb.PER_PARTICLE
        r.implicit_coupling = implicit
    c.send(reply, 0, pb.SETUP)
    d, s, p = c.recv(), c.recv(), c.recv()
    assert d.HasField("interface_definition") and s.HasField("interface_state")
    assert p.HasField("dt_proposal") and p.dt_proposal.dt > 0
    return d.interface_definition


def loads(n, fy):
    def fill(e):
        e.interface_loads.kind = pb.PER_PARTICLE
        e.interface_loads.force.extend([0.0, fy] * n)
    return fill


def control(t, dt, stop=False, iteration=0):
    def fill(e):
        e.step_control.time, e.step_control.dt, e.step_control.stop = t, dt, stop
        e.step_control.iteration = iteration
    return fill


def stage(c, n, fy, step, st, t=0.0, dt=1e-3, iteration=0):
    """Loads fy per particle + the order of (step, st); returns the beam's InterfaceState."""
    c.send(loads(n, fy), step, st)
    c.send(control(t, dt, iteration=iteration), step, st)
    e = c.recv()
    assert e.HasField("interface_state") and (e.step, e.stage) == (step, st), e
    return e.interface_state


def state_values(s):
    return list(s.position) + list(s.velocity) + list(s.normal)


def stop_beam(b, c):
    if b.poll() is None:
        b.kill()
        b.wait()
    b.stderr.close()
    c.sock.close(linger=0)
    c.ctx.term()


class BadMessages(unittest.TestCase):
    def expect_error(self, c, words):
        e = c.recv()
        self.assertTrue(e.HasField("error"), e)
        self.assertFalse(e.error.fatal)
        self.assertIn(words, e.error.reason)

    def test_rejects_bad_messages_and_carries_on(self):
        with tempfile.TemporaryDirectory() as tmp:
            c = FakeCoupler(tmp)
            b = start_beam(tmp, c.ep)
            try:
                d = setup(c)
                n = len(d.id)
                c.send_raw(b"\xff\x00garbage")
                self.expect_error(c, "malformed")
                c.send(loads(n, 1.0), 1, pb.PREDICT, run_id="other")
                self.expect_error(c, "run id")
                c.send(loads(n, 1.0), 1, pb.PREDICT, version=2)
                self.expect_error(c, "protocol version 2")
                c.send(loads(n, 1.0), 1, pb.PREDICT, seq=1)  # replays the handshake reply's number
                self.expect_error(c, "sequence")
                c.send(loads(n, 1.0), 1, pb.PREDICT, sender=pb.FLUID)
                self.expect_error(c, "only the coupler")
                c.send(control(0.0, 1e-3), 1, pb.PREDICT)  # step control before the loads
                self.expect_error(c, "out of order")
                # A proper step: PREDICT then CORRECT from the same committed state.
                c.send(loads(n, 1e-3), 1, pb.PREDICT)
                c.send(control(0.0, 1e-3), 1, pb.PREDICT)
                sp = c.recv()
                self.assertTrue(sp.HasField("interface_state"), sp)
                self.assertAlmostEqual(sp.interface_state.time, 0.5e-3)
                c.send(loads(n, 1e-3), 1, pb.CORRECT)
                c.send(control(0.0, 1e-3), 1, pb.CORRECT)
                sc = c.recv()
                self.assertAlmostEqual(sc.interface_state.time, 1e-3)
                # Uniform load from rest: tip velocity ~ a t (restart from t^n: 2x, not 3x).
                vp, vc = sp.interface_state.velocity[-1], sc.interface_state.velocity[-1]
                self.assertAlmostEqual(vc / vp, 2.0, delta=0.05)
                c.send(control(0.0, 1e-3), 1, pb.COMMIT)
                ack = c.recv()
                self.assertTrue(ack.HasField("dt_proposal"), ack)
                self.assertEqual((ack.step, ack.stage), (1, pb.COMMIT))

                def fatal(e):
                    e.error.fatal, e.error.reason = True, "fluid participant died (test)"
                c.send(fatal, 1, pb.COMMIT)
                rc = b.wait(timeout=5)
                err = b.stderr.read()
                self.assertEqual(rc, 3, err)
                self.assertIn("fluid participant died", err)
            finally:
                if b.poll() is None:
                    b.kill()
                    b.wait()

    def test_silent_coupler_detected_within_timeout(self):
        with tempfile.TemporaryDirectory() as tmp:
            c = FakeCoupler(tmp)
            b = start_beam(tmp, c.ep)
            try:
                setup(c)
                t0 = time.time()
                rc = b.wait(timeout=5)  # we never answer again (heartbeat_timeout 0.6 s)
                took = time.time() - t0
                err = b.stderr.read()
                self.assertEqual(rc, 3, err)
                self.assertIn("coupler silent", err)
                self.assertLess(took, 1.5)
            finally:
                if b.poll() is None:
                    b.kill()
                    b.wait()


class ImplicitCoupling(unittest.TestCase):
    FY_P, FY_A, FY_B = 1e-3, 2e-3, -1e-3  # N per particle: PREDICT, iteration 0, iteration 1

    def run_beam(self, tmp, name, correct_loads):
        """One beam: step 1 PREDICT, CORRECT once per entry of correct_loads (iterations 0, 1,
        ...), COMMIT, then the PREDICT of step 2. Returns the CORRECT answers and that PREDICT."""
        d = os.path.join(tmp, name)
        os.makedirs(d)
        c = FakeCoupler(d)
        b = start_beam(d, c.ep)
        try:
            n = len(setup(c, implicit=True).id)
            stage(c, n, self.FY_P, 1, pb.PREDICT)
            answers = [stage(c, n, fy, 1, pb.CORRECT, iteration=k)
                       for k, fy in enumerate(correct_loads)]
            c.send(control(0.0, 1e-3), 1, pb.COMMIT)
            ack = c.recv()
            self.assertTrue(ack.HasField("dt_proposal"), ack)
            nxt = stage(c, n, self.FY_P, 2, pb.PREDICT, t=1e-3)
            return answers, nxt
        finally:
            stop_beam(b, c)

    def test_repeated_correct_restarts_from_committed_state(self):
        with tempfile.TemporaryDirectory() as tmp:
            (s_a, s_b), next_1 = self.run_beam(tmp, "iterated", [self.FY_A, self.FY_B])
            (fresh_b,), next_2 = self.run_beam(tmp, "fresh", [self.FY_B])
            self.assertAlmostEqual(s_b.time, 1e-3)
            # The loads matter (else the equalities below prove nothing): the tip moves apart.
            self.assertGreater(abs(s_a.position[-1] - s_b.position[-1]), 1e-9)
            # Iteration 1 from t^n, not from iteration 0's end: bit-identical to a first CORRECT.
            self.assertEqual(state_values(s_b), state_values(fresh_b))
            # The COMMIT took the last iteration: the next step starts from the same state.
            self.assertEqual(state_values(next_1), state_values(next_2))

    def refused(self, implicit, order_stage, words):
        with tempfile.TemporaryDirectory() as tmp:
            c = FakeCoupler(tmp)
            b = start_beam(tmp, c.ep)
            try:
                n = len(setup(c, implicit=implicit).id)
                if order_stage == pb.CORRECT:
                    stage(c, n, self.FY_P, 1, pb.PREDICT)
                c.send(loads(n, self.FY_P), 1, order_stage)
                c.send(control(0.0, 1e-3, iteration=1), 1, order_stage)
                e = c.recv()
                self.assertTrue(e.HasField("error"), e)
                self.assertFalse(e.error.fatal)
                self.assertEqual(e.error.about, pb.COUPLER)
                self.assertIn(words, e.error.reason)
                rc = b.wait(timeout=5)
                err = b.stderr.read()
                self.assertEqual(rc, 3, err)
                self.assertIn(words, err)
            finally:
                stop_beam(b, c)

    def test_iteration_refused_in_explicit_run(self):
        self.refused(False, pb.CORRECT,
                     "step_control.iteration = 1 in a CORRECT order of an explicitly coupled run")

    def test_iteration_refused_in_predict_order(self):
        self.refused(True, pb.PREDICT, "step_control.iteration = 1 in a PREDICT order")


if __name__ == "__main__":
    unittest.main(verbosity=2)
