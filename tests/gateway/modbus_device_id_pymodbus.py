#!/usr/bin/python3
"""Modbus device identification (0x2B / 0x0E) of the real gyrogate binary, read with pymodbus
(Debian's python3-pymodbus), a client the project did not write.

usage: modbus_device_id_pymodbus.py GYROGATE   (exit 0: every check passed)

Starts gyrogate with Modbus TCP on a free loopback port (no gyro, no CAN interface: the daemon
runs on and retries them), waits for the port (up to 20 s), then reads the basic, regular and
extended objects and one object, and checks the values against `gyrogate --print-eds` (the same
identity: vendor name, product name) and the fixed texts.
"""
import socket
import subprocess
import sys
import tempfile
import time

from pymodbus.client import ModbusTcpClient
from pymodbus.mei_message import ReadDeviceInformationRequest


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def fail(message):
    print("FAILED: " + message)
    sys.exit(1)


def main():
    gyrogate = sys.argv[1]
    eds = subprocess.run([gyrogate, "--print-eds"], capture_output=True, text=True, check=True).stdout
    fields = dict(line.split("=", 1) for line in eds.splitlines() if "=" in line and not line.startswith(";"))
    port = free_port()
    with tempfile.TemporaryDirectory() as tmp:
        log = open(tmp + "/log.txt", "w")
        daemon = subprocess.Popen([gyrogate, "--device", tmp + "/no-gyro", "--can-interface",
                                   "gg-none0", "--modbus-port", str(port)], stdout=log, stderr=log)
        try:
            deadline = time.monotonic() + 20
            while True:
                try:
                    socket.create_connection(("127.0.0.1", port), timeout=1).close()
                    break
                except OSError:
                    if time.monotonic() > deadline or daemon.poll() is not None:
                        fail("gyrogate did not listen on port %d: %s" % (port, open(tmp + "/log.txt").read()))
                    time.sleep(0.05)
            client = ModbusTcpClient("127.0.0.1", port=port, timeout=5)
            if not client.connect():
                fail("pymodbus could not connect")
            basic = client.execute(ReadDeviceInformationRequest(read_code=1, object_id=0, unit=1))
            if basic.isError():
                fail("basic identification: %s" % basic)
            info = basic.information
            if sorted(info) != [0, 1, 2]:
                fail("basic objects %s, want 0, 1, 2" % sorted(info))
            if info[0].decode() != fields["VendorName"]:
                fail("VendorName %r, the EDS says %r" % (info[0], fields["VendorName"]))
            if info[1].decode() != fields["OrderCode"]:
                fail("ProductCode %r, the EDS's OrderCode is %r" % (info[1], fields["OrderCode"]))
            revision = int(fields["RevisionNumber"], 16)
            if info[2].decode() != "%d.%d" % (revision >> 16, revision & 0xFFFF):
                fail("MajorMinorRevision %r, the EDS's revision is 0x%08X" % (info[2], revision))
            if basic.conformity != 0x83:
                fail("conformity level 0x%02X, want 0x83" % basic.conformity)
            regular = client.execute(ReadDeviceInformationRequest(read_code=2, object_id=0, unit=1))
            if regular.isError() or sorted(regular.information) != [0, 1, 2, 3, 4, 5]:
                fail("regular objects: %s" % getattr(regular, "information", regular))
            if regular.information[4].decode() != fields["ProductName"]:
                fail("ProductName %r" % regular.information[4])
            if regular.information[5].decode() != fields["Description"]:
                fail("ModelName %r, the EDS Description is %r" % (regular.information[5], fields["Description"]))
            extended = client.execute(ReadDeviceInformationRequest(read_code=3, object_id=0, unit=1))
            if extended.isError() or 0x80 not in extended.information:
                fail("extended objects: %s" % getattr(extended, "information", extended))
            if extended.information[0x80].decode() != "none":
                fail("model identity %r without a model, want 'none'" % extended.information[0x80])
            one = client.execute(ReadDeviceInformationRequest(read_code=4, object_id=3, unit=1))
            # VendorUrl: the settings' identity.vendor_url, by default the note that it is not set.
            if one.isError() or list(one.information) != [3] or one.information[3] != b"not set: identity.vendor_url":
                fail("object 3 alone: %s" % getattr(one, "information", one))
            client.close()
            print("device identification read with pymodbus: %s" %
                  {k: v.decode() for k, v in extended.information.items()})
        finally:
            daemon.terminate()
            daemon.wait(timeout=20)
    return 0


if __name__ == "__main__":
    sys.exit(main())
