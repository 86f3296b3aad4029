#!/usr/bin/python3
"""tools/hilemu_ctl.py against a stand-in endpoint on a real Unix socket (label unit; the real
endpoint is driven by tests/hilemu/control_test.cpp). What matters to a test script: each method
sends the request the protocol documents, matches its answer by id (skipping a late answer of an
earlier request), raises ControlError with the endpoint's text for an error answer and when the run
has ended, and the CLI exits 0/2 as `hilemu ctl` does.

  hilemu_ctl_test.py SOURCE_DIR
"""

import json
import os
import socket
import subprocess
import sys
import tempfile
import threading
import unittest

sys.path.insert(0, os.path.join(sys.argv.pop(1) if len(sys.argv) > 1 else ".", "tools"))
import hilemu_ctl  # noqa: E402


class StandIn:
    """Answers each request line with `answer(request)`; records the requests."""

    def __init__(self, path, answer):
        self.requests = []
        self._server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._server.bind(path)
        self._server.listen(4)
        self._answer = answer
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self):
        while True:
            try:
                connection, _ = self._server.accept()
            except OSError:
                return
            with connection:
                buffer = b""
                while True:
                    chunk = connection.recv(65536)
                    if not chunk:
                        break
                    buffer += chunk
                    while b"\n" in buffer:
                        line, buffer = buffer.split(b"\n", 1)
                        request = json.loads(line)
                        self.requests.append(request)
                        for answer in self._answer(request):
                            if answer is None:
                                connection.close()
                                return
                            connection.sendall(json.dumps(answer).encode() + b"\n")

    def close(self):
        self._server.close()


def ok(request, **result):
    return {"id": request.get("id"), "ok": True, "tick": 42, **result}


class ClientTest(unittest.TestCase):
    def setUp(self):
        self.directory = tempfile.TemporaryDirectory()
        self.path = os.path.join(self.directory.name, "control.sock")

    def tearDown(self):
        self.directory.cleanup()

    def serve(self, answer):
        stand_in = StandIn(self.path, answer)
        self.addCleanup(stand_in.close)
        return stand_in

    def test_methods_send_the_documented_requests(self):
        stand_in = self.serve(lambda request: [ok(request)])
        with hilemu_ctl.Control(self.path) as control:
            self.assertEqual(control.set_friction(0.3, wheels=["FL", "RL"])["tick"], 42)
            control.set_wind(velocity_y=12)
            control.start_scenario("step_steer", {"speed": 80})
            control.inject_fault({"kind": "stuck", "signal": "YAW_ACCEL.YawRate", "value": 0})
            control.clear_fault(all=True)
            control.marker("lap 2")
            control.stop()
        sent = [{key: value for key, value in request.items() if key != "id"} for request in stand_in.requests]
        self.assertEqual(sent, [
            {"command": "set_friction", "value": 0.3, "wheels": ["FL", "RL"]},
            {"command": "set_wind", "velocity_x": 0.0, "velocity_y": 12},
            {"command": "scenario.start", "name": "step_steer", "options": {"speed": 80}},
            {"command": "fault.inject", "fault": {"kind": "stuck", "signal": "YAW_ACCEL.YawRate", "value": 0}},
            {"command": "fault.clear", "all": True},
            {"command": "marker", "text": "lap 2"},
            {"command": "stop"},
        ])
        self.assertEqual(len({request["id"] for request in stand_in.requests}), 7, "every request has its own id")

    def test_an_error_answer_raises_with_the_endpoints_text(self):
        self.serve(lambda request: [{"id": request["id"], "ok": False, "error": "busy: 256 commands are waiting"}])
        with hilemu_ctl.Control(self.path) as control:
            with self.assertRaises(hilemu_ctl.ControlError) as raised:
                control.status()
            self.assertIn("busy", str(raised.exception))
            self.assertFalse(raised.exception.answer["ok"])

    def test_a_late_answer_of_an_earlier_request_is_skipped(self):
        self.serve(lambda request: [{"id": -5, "ok": True, "tick": 1}, ok(request)])
        with hilemu_ctl.Control(self.path) as control:
            self.assertEqual(control.status()["tick"], 42)

    def test_the_end_of_the_run_is_an_error_not_a_hang(self):
        self.serve(lambda request: [None])
        with hilemu_ctl.Control(self.path, timeout=2) as control:
            with self.assertRaises(hilemu_ctl.ControlError) as raised:
                control.status()
            self.assertIn("closed the connection", str(raised.exception))

    def test_no_endpoint_is_a_clear_error(self):
        with self.assertRaises(hilemu_ctl.ControlError) as raised:
            hilemu_ctl.Control(self.path)
        self.assertIn("cannot connect", str(raised.exception))

    def test_key_value_arguments_as_hilemu_ctl_reads_them(self):
        self.assertEqual(hilemu_ctl.parse_arguments(["value=0.3", 'wheels=["FL"]', "options.speed=80", "text=lap 2"]),
                         {"value": 0.3, "wheels": ["FL"], "options": {"speed": 80}, "text": "lap 2"})

    def test_the_program_exits_0_on_ok_and_2_on_an_error_answer(self):
        self.serve(lambda request: [ok(request) if request["command"] == "status"
                                    else {"id": request["id"], "ok": False, "error": "no"}])
        script = hilemu_ctl.__file__
        good = subprocess.run([sys.executable, script, "--socket", self.path, "status"], capture_output=True, text=True)
        self.assertEqual(good.returncode, 0, good.stderr)
        self.assertTrue(json.loads(good.stdout)["ok"])
        bad = subprocess.run([sys.executable, script, "--socket", self.path, "stop"], capture_output=True, text=True)
        self.assertEqual(bad.returncode, 2)


if __name__ == "__main__":
    unittest.main()
