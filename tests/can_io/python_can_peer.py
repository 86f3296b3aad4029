#!/usr/bin/python3
"""A python-can node for the can_io vcan tests (run with Debian's /usr/bin/python3, which has python-can).

  python_can_peer.py IFACE    answer requests until the stop frame, like a small ECU:
                              0x100 (classic) -> 0x180 with the payload reversed,
                              0x101 (CAN FD)  -> 0x181 (CAN FD, BRS) with every byte + 1,
                              0x1FE           -> an error frame (bus-off, controller tx passive,
                                                 error counters tx 255 rx 0), as a failing node's
                                                 driver would report it,
                              0x1FF           -> print the number answered and exit

Prints "ready" once its socket is bound, so the test knows when to start. One process serves the
whole scenario because `import can` alone takes some 20 s under qemu's TCG.
"""

import sys

import can

BUS_OFF, CONTROLLER, COUNTERS = 0x40, 0x04, 0x200
TX_PASSIVE = 0x20


def ecu(bus):
    print("ready", flush=True)
    answered = 0
    while True:
        message = bus.recv(timeout=60)
        if message is None:
            print("timed out waiting for requests", file=sys.stderr)
            return 1
        if message.arbitration_id == 0x1FF:
            print(f"answered {answered}", flush=True)
            return 0
        if message.arbitration_id == 0x1FE:
            bus.send(can.Message(arbitration_id=BUS_OFF | CONTROLLER | COUNTERS, is_extended_id=False,
                                 is_error_frame=True, data=[0, TX_PASSIVE, 0, 0, 0, 0, 255, 0]))
            continue
        if message.arbitration_id == 0x100 and not message.is_fd:
            reply = can.Message(arbitration_id=0x180, is_extended_id=False,
                                data=bytes(reversed(message.data)))
        elif message.arbitration_id == 0x101 and message.is_fd:
            reply = can.Message(arbitration_id=0x181, is_extended_id=False, is_fd=True,
                                bitrate_switch=True, data=bytes((b + 1) & 0xFF for b in message.data))
        else:
            continue
        bus.send(reply)
        answered += 1


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    with can.Bus(interface="socketcan", channel=sys.argv[1], fd=True) as bus:
        return ecu(bus)


if __name__ == "__main__":
    sys.exit(main())
