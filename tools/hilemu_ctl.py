#!/usr/bin/python3
"""Client of hilemu's live control API (docs/control.md), standard library only.

As a module (tools/ on sys.path):

    from hilemu_ctl import Control
    with Control("/tmp/hilemu.sock") as control:
        print(control.call("status")["tick"])
        control.set_friction(0.3, wheels=["FL", "RL"])
        control.inject_fault({"kind": "stuck", "signal": "YAW_ACCEL.YawRate", "value": 0})
        control.marker("fault on")

Every method returns the answer (a dict with "ok": true and "tick", the tick the command took
effect); an error answer raises ControlError with the endpoint's text (and the answer as .answer).

As a program:

    hilemu_ctl.py --socket /tmp/hilemu.sock status
    hilemu_ctl.py --socket /tmp/hilemu.sock set_friction value=0.3 'wheels=["FL","RL"]'
"""

import argparse
import itertools
import json
import os
import socket
import sys


class ControlError(Exception):
    """An error answer, or no answer (then .answer is None)."""

    def __init__(self, message, answer=None):
        super().__init__(message)
        self.answer = answer


class Control:
    """One connection to `hilemu run --control PATH` (or, with tcp=(host, port), --control-tcp)."""

    def __init__(self, path=None, timeout=5.0, tcp=None):
        self.timeout = timeout
        if tcp is not None:
            self._socket = socket.create_connection(tcp, timeout=timeout)
        else:
            path = path or os.environ.get("HILEMU_CONTROL")
            if not path:
                raise ControlError("no socket: give the path (hilemu run --control PATH) or set HILEMU_CONTROL")
            self._socket = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self._socket.settimeout(timeout)
            try:
                self._socket.connect(path)
            except OSError as error:
                self._socket.close()
                raise ControlError(f"{path}: cannot connect: {error}") from error
        self._buffer = b""
        self._ids = itertools.count(1)

    def close(self):
        self._socket.close()

    def __enter__(self):
        return self

    def __exit__(self, *exception):
        self.close()

    def request(self, request):
        """Sends one request (a dict; an "id" is added) and returns the answer dict, ok or not."""
        request = dict(request)
        request.setdefault("id", next(self._ids))
        try:
            self._socket.sendall(json.dumps(request, separators=(",", ":")).encode() + b"\n")
        except (BrokenPipeError, ConnectionResetError) as error:
            # The endpoint refused the connection (too many clients) and closed it: its reason is the
            # line it wrote first, still there to read.
            try:
                return json.loads(self._read_line())
            except (ControlError, OSError, ValueError):
                raise ControlError(f"the endpoint closed the connection: {error}") from error
        # Answers come in the order the endpoint gives them: skip any of an earlier request
        # (one that timed out here) until ours.
        while True:
            answer = json.loads(self._read_line())
            if answer.get("id") == request["id"] or answer.get("id") is None:
                return answer

    def call(self, command, **arguments):
        """`command` with its arguments; the answer, or ControlError for an error answer."""
        answer = self.request({"command": command, **arguments})
        if not answer.get("ok"):
            raise ControlError(f"{command}: {answer.get('error')}", answer)
        return answer

    def _read_line(self):
        while b"\n" not in self._buffer:
            try:
                chunk = self._socket.recv(65536)
            except socket.timeout as error:
                raise ControlError(f"no answer within {self.timeout} s") from error
            if not chunk:
                raise ControlError("the endpoint closed the connection (the run ended?)")
            self._buffer += chunk
        line, self._buffer = self._buffer.split(b"\n", 1)
        return line.decode()

    # The commands (docs/control.md).
    def status(self):
        return self.call("status")

    def state(self):
        return self.call("state")

    def set_friction(self, value=None, wheels=None, clear=False):
        if clear:
            return self.call("set_friction", clear=True)
        arguments = {"value": value}
        if wheels is not None:
            arguments["wheels"] = list(wheels)
        return self.call("set_friction", **arguments)

    def set_wind(self, velocity_x=0.0, velocity_y=0.0, clear=False):
        if clear:
            return self.call("set_wind", clear=True)
        return self.call("set_wind", velocity_x=velocity_x, velocity_y=velocity_y)

    def start_scenario(self, name, options=None, driver=None):
        arguments = {"name": name, "options": dict(options or {})}
        if driver is not None:
            arguments["driver"] = driver
        return self.call("scenario.start", **arguments)

    def stop_scenario(self):
        return self.call("scenario.stop")

    def reset_scenario(self):
        return self.call("scenario.reset")

    def inject_fault(self, fault):
        return self.call("fault.inject", fault=dict(fault))

    def clear_fault(self, name=None, all=False):  # noqa: A002 (the protocol's key)
        return self.call("fault.clear", all=True) if all else self.call("fault.clear", name=name)

    def marker(self, text):
        return self.call("marker", text=text)

    def stop(self):
        return self.call("stop")


def parse_arguments(pairs):
    """key=value pairs as hilemu ctl reads them: JSON values, else strings; a.b=v nests."""
    arguments = {}
    for pair in pairs:
        key, equals, text = pair.partition("=")
        if not equals or not key:
            raise ValueError(f"'{pair}' is not key=value")
        try:
            value = json.loads(text)
        except ValueError:
            value = text
        target = arguments
        *parents, last = key.split(".")
        for parent in parents:
            target = target.setdefault(parent, {})
        target[last] = value
    return arguments


def main(argv=None):
    parser = argparse.ArgumentParser(description="send one command to hilemu run --control PATH")
    parser.add_argument("--socket", default=os.environ.get("HILEMU_CONTROL"), help="default: $HILEMU_CONTROL")
    parser.add_argument("--timeout", type=float, default=5.0)
    parser.add_argument("command", help="status, state, set_friction, ... or a whole JSON request")
    parser.add_argument("arguments", nargs="*", help="key=value")
    options = parser.parse_args(argv)
    try:
        if options.command.startswith("{"):
            request = json.loads(options.command)
        else:
            request = {"command": options.command, **parse_arguments(options.arguments)}
        with Control(options.socket, timeout=options.timeout) as control:
            answer = control.request(request)
    except (ControlError, ValueError, OSError) as error:
        print(f"hilemu_ctl: error: {error}", file=sys.stderr)
        return 2
    print(json.dumps(answer))
    return 0 if answer.get("ok") else 2


if __name__ == "__main__":
    sys.exit(main())
