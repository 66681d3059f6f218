#!/usr/bin/python3
"""A scripted CANopen master (python-can, Debian's python3-can) against the real gyrogate on
vcan0, inside the User-Mode Linux guest (ctest entry integration_canopen_master_vcan):

  boot-up:   gyrogate (node 5) started; its boot-up frame 0x705 [00] must arrive; the delay from
             the process start is printed (measured, asserted only against a generous 5 s);
  identity:  SDO uploads of 0x1000, 0x1018 sub 0-4, (segmented) 0x1008 and the rate PDO's
             mapping 0x1A00, checked against `gyrogate --print-eds`;
  heartbeat: SDO download 0x1017 = 200 ms; then every heartbeat of the next 2.5 s on the bus
             (kernel receive times, however late this script reads them) is one byte (5,
             operational) and their mean period is printed and checked within 100..400 ms;
  NMT:       "stop": after the first heartbeat saying 4 (stopped), zero rate frames (0x185) until
             "start"; in pre-operational (between them) the counter's PDO value object (0x2000
             sub 3) reads the last counter sent; after "start" the rate frames resume and their counter continues from the
             last one before "stop", without a gap, over 200 frames.
  settings:  the gateway runs from a settings file (node 5, an [identity] table): 0x1018 sub 1-4,
             0x1008, 0x1014 (EMCY 0x085), 0x1005 (SYNC 0x080) read back what it says; 0x1014
             with bit 31 (EMCY off) is refused (0x06090030);
  SYNC:      transmission type 10 (0x1800 sub 2): no rate frame without SYNC, then 10 times ten
             SYNCs: exactly one rate frame each time, after the tenth SYNC;
  store:     0x1010 "save": the settings file is replaced (a new inode, no temporary file left)
             and says mode "sync", sync_every 10; a wrong signature: abort 0x08000020, the file
             untouched; 0x1011 "load": transmission type 0xFF and heartbeat 1000 ms again, rate
             frames flow, the file unchanged until the next "save";
  0x1003:    the EMCY history reads its count and is cleared by writing 0;
  node id:   Modbus holding register 32 = 6 keeps node 5 until NMT reset node: then the boot-up
             comes on 0x706 and SDO answers on 0x586 (0x1014 = 0x086); the Modbus restart
             command (6) sends the boot-up again.

usage: canopen_master.py GYROGATE GYROCAL WORKDIR     (exit 0: every check passed)
"""
import os
import socket
import subprocess
import sys
import time

import can

NODE = 5
RATE_ID = 0x180 + NODE
NEW_NODE = 6
MODBUS_PORT = 15020
SDO_NODE = [NODE]  # the node id SDO requests go to (changes with the node id test)


def fail(message):
    print("FAILED: " + message, flush=True)
    sys.exit(1)


PUSHED_BACK = []  # a message read past the end of a bus-time window, delivered next


def next_message(bus, timeout_s):
    if PUSHED_BACK:
        return PUSHED_BACK.pop()
    return bus.recv(timeout=timeout_s)


def recv_until(bus, predicate, timeout_s, sink=None):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        m = next_message(bus, max(0.0, end - time.monotonic()))
        if m is None:
            continue
        if sink is not None:
            sink.append((m.timestamp, m))
        if predicate(m):
            return m
    return None


def collect_bus_time(bus, seconds, limit_s=60):
    """The messages that arrived on the bus (kernel receive time, python-can's timestamp) during
    the next `seconds`, however long this script takes to read them (a loaded guest reads the
    queue late), within `limit_s` of reading."""
    start = time.time()
    out = []
    end = time.monotonic() + limit_s
    while time.monotonic() < end:
        m = next_message(bus, 0.2)
        if m is None:
            if time.time() > start + seconds + 0.5:
                break  # the window is over and nothing more is queued
            continue
        if m.timestamp >= start + seconds:
            PUSHED_BACK.append(m)
            break
        out.append((m.timestamp, m))
    return out


SDO_RETRIES = [0]


def sdo(bus, request, attempts=3):
    # As a master does: an SDO request unanswered within its timeout (2 s) is sent again (twice
    # at most); the retries are counted and printed. An answer names the object it is about
    # (bytes 1-3, except segments): a late answer to an earlier attempt or request that does
    # not is skipped, so that a slow guest cannot hand one object's value to the next request.
    def answers(m):
        if m.arbitration_id != 0x580 + SDO_NODE[0] or m.is_extended_id:
            return False
        if request[0] & 0xE0 == 0x60:  # upload segment: a segment answer (or an abort)
            return m.data[0] & 0xE0 in (0x00, 0x80)
        return bytes(m.data[1:4]) == bytes(request[1:4])
    for attempt in range(attempts):
        bus.send(can.Message(arbitration_id=0x600 + SDO_NODE[0], data=bytes(request), is_extended_id=False))
        m = recv_until(bus, answers, 2 if attempts > 1 else 20)
        if m is not None:
            return bytes(m.data)
        SDO_RETRIES[0] += 1
        print("SDO request %s unanswered within 2 s (attempt %d)" % (bytes(request).hex(), attempt + 1),
              flush=True)
    fail("no SDO answer to %s after 3 attempts" % bytes(request).hex())


def upload(bus, index, sub):
    a = sdo(bus, [0x40, index & 0xFF, index >> 8, sub, 0, 0, 0, 0])
    if a[0] == 0x80:
        fail("SDO upload 0x%04X/%d aborted: 0x%08X" % (index, sub, int.from_bytes(a[4:8], "little")))
    if a[0] == 0x41:  # segmented
        size = int.from_bytes(a[4:8], "little")
        out = b""
        toggle = 0
        while True:
            # One attempt with a long timeout: a repeated segment request would carry the
            # toggle the server already answered.
            s = sdo(bus, [0x60 | (toggle << 4), 0, 0, 0, 0, 0, 0, 0], attempts=1)
            if (s[0] >> 4) & 1 != toggle or s[0] & 0xE0:
                fail("bad segment answer %s" % s.hex())
            n = 7 - ((s[0] >> 1) & 7)
            out += s[1:1 + n]
            if s[0] & 1:
                break
            toggle ^= 1
        if len(out) != size:
            fail("segmented upload of 0x%04X: %d bytes, announced %d" % (index, len(out), size))
        return out
    n = 4 - ((a[0] >> 2) & 3)
    return int.from_bytes(a[4:4 + n], "little")


def nmt(bus, command, node=NODE):
    bus.send(can.Message(arbitration_id=0x000, data=bytes([command, node]), is_extended_id=False))


def download(bus, index, sub, value, size):
    command = {1: 0x2F, 2: 0x2B, 4: 0x23}[size]
    return sdo(bus, [command, index & 0xFF, index >> 8, sub] + list(value.to_bytes(4, "little")))


def expect_download(bus, index, sub, value, size):
    a = download(bus, index, sub, value, size)
    if a != bytes([0x60, index & 0xFF, index >> 8, sub, 0, 0, 0, 0]):
        fail("SDO download 0x%04X/%d = 0x%X answered %s" % (index, sub, value, a.hex()))


def modbus_write(register, value):
    """Modbus TCP function 6 (write single register) to unit 1; fails unless echoed."""
    with socket.create_connection(("127.0.0.1", MODBUS_PORT), timeout=10) as c:
        pdu = bytes([6]) + register.to_bytes(2, "big") + value.to_bytes(2, "big")
        c.sendall(b"\x00\x01\x00\x00" + (len(pdu) + 1).to_bytes(2, "big") + b"\x01" + pdu)
        answer = b""
        while len(answer) < 7 + len(pdu):
            chunk = c.recv(64)
            if not chunk:
                break
            answer += chunk
        if answer[7:] != pdu:
            fail("Modbus write of %d to holding register %d answered %s" % (value, register, answer.hex()))


def settings_file_state(path):
    st = os.stat(path)
    return st.st_ino, open(path).read()


def main():
    gyrogate, gyrocal, work = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    config = os.path.join(work, "gyrogate.toml")
    with open(config, "w") as f:
        f.write("[can]\nnode_id = %d\n[modbus]\ntcp_port = %d\n"
                "[identity]\nvendor_id = 0x000001AB\nserial_number = 4711\n"
                "product_number = 0x00010002\nrevision_number = 0x00030004\n"
                "product_name = \"canopen master test unit\"\n"
                "vendor_url = \"https://example.com/gyrogate-test\"\n" % (NODE, MODBUS_PORT))
    eds = subprocess.run([gyrogate, "--print-eds", "--config", config], capture_output=True,
                         text=True, check=True).stdout
    fields = dict(l.split("=", 1) for l in eds.splitlines() if "=" in l and not l.startswith(";"))
    sections = {}  # "1A00sub1" -> {"DefaultValue": "0x20000118", ...}
    section = None
    for l in eds.splitlines():
        if l.startswith("["):
            section = sections.setdefault(l.strip("[]"), {})
        elif "=" in l and section is not None and not l.startswith(";"):
            k, v = l.split("=", 1)
            section[k] = v
    link = os.path.join(work, "gyro")
    sim_log = open(os.path.join(work, "gyrocal.log"), "w")
    sim = subprocess.Popen([gyrocal, "simulate", "--scenario", "static", "--preset", "stim300",
                            "--samples", "5000", "--rate-hz", "500", "--pty", link, "--format",
                            "stim300_rate", "--realtime", "--repeat"], stderr=sim_log,
                           stdout=sim_log)
    end = time.monotonic() + 20
    while not os.path.exists(link):
        if time.monotonic() > end or sim.poll() is not None:
            fail("gyrocal did not create %s" % link)
        time.sleep(0.02)
    # Only the node's frames the checks need (not the z and aux PDOs), and a receive buffer that
    # holds seconds of them: a master that falls behind in the slow guest must not lose the SDO
    # answers in its own socket's queue.
    # The rate frames only while a check needs them: reading 500 a second leaves a script in a
    # loaded guest behind on its SDO answers.
    ids = [0x580 + NODE, 0x700 + NODE, 0x080 + NODE, 0x480 + NODE, 0x580 + NEW_NODE,
           0x700 + NEW_NODE]
    without_rates = [{"can_id": i, "can_mask": 0x7FF, "extended": False} for i in ids]
    with_rates = without_rates + [{"can_id": RATE_ID, "can_mask": 0x7FF, "extended": False}]
    bus = can.interface.Bus(channel="vcan0", interface="socketcan", can_filters=without_rates)
    # SO_RCVBUF alone is capped at net.core.rmem_max (about 280 frames): root in the guest may
    # force past it. A reader that dropped frames would fail the counter checks, not the gateway.
    so_rcvbufforce = getattr(socket, "SO_RCVBUFFORCE", 33)
    try:
        bus.socket.setsockopt(socket.SOL_SOCKET, so_rcvbufforce, 16 << 20)
    except PermissionError:
        bus.socket.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 16 << 20)
    print("receive buffer: %d bytes" % bus.socket.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF),
          flush=True)
    log_path = os.path.join(work, "gyrogate.log")
    log = open(log_path, "w")
    # python-can's message timestamp is the kernel's receive time (SO_TIMESTAMP, wall clock): the
    # delay is from just before the start to the frame on the bus, whenever this script reads it.
    started = time.time()
    # Without Modbus here: a Modbus server beside the 500 Hz stream leaves the slow guest too
    # little time for this script (the node id part below runs a second daemon with Modbus).
    daemon = subprocess.Popen([gyrogate, "--config", config, "--device", link, "--can-interface",
                               "vcan0", "--no-compensation", "--no-modbus"], stdout=log, stderr=log)
    try:
        boot = recv_until(bus, lambda m: m.arbitration_id == 0x700 + NODE, 20)
        if boot is None:
            fail("no boot-up frame: " + open(log_path).read())
        delay_ms = (boot.timestamp - started) * 1000.0
        print("boot-up 0x%03X %s on the bus %.1f ms after the process start" %
              (boot.arbitration_id, bytes(boot.data).hex(), delay_ms), flush=True)
        # The gateway's own part: from its main() to the boot-up (its log line), without the
        # guest's process creation and loading of the C++ runtime before main().
        own = None
        end = time.monotonic() + 5
        while own is None and time.monotonic() < end:
            own = next((l for l in open(log_path) if "boot-up sent" in l), None)
            time.sleep(0.05)
        print("gyrogate: %s" % (own.split(" info ", 1)[-1].strip() if own else "(no boot-up log line)"),
              flush=True)
        if bytes(boot.data) != b"\x00":
            fail("the first frame on 0x%03X is %s, not the boot-up [00]" % (0x700 + NODE, bytes(boot.data).hex()))
        if delay_ms > 5000:
            fail("boot-up %.0f ms after the start (limit 5 s even in the UML guest)" % delay_ms)

        if upload(bus, 0x1000, 0) != 0:
            fail("device type is not 0")
        ident = [upload(bus, 0x1018, s) for s in range(5)]
        print("0x1018: highest sub %d, vendor 0x%08X, product 0x%08X, revision 0x%08X, serial 0x%08X" %
              tuple(ident), flush=True)
        if ident[0] != 4 or ident[1] != int(fields["VendorNumber"], 16) or \
                ident[2] != int(fields["ProductNumber"], 16) or ident[3] != int(fields["RevisionNumber"], 16):
            fail("0x1018 %s differs from the EDS" % ident)
        if ident[1:] != [0x1AB, 0x00010002, 0x00030004, 4711]:
            fail("0x1018 %s, the settings say vendor 0x1AB, product 0x00010002, revision "
                 "0x00030004, serial 4711" % ident)
        name = upload(bus, 0x1008, 0)
        if name.decode() != fields["ProductName"] or name.decode() != "canopen master test unit":
            fail("0x1008 %r, the EDS says %r" % (name, fields["ProductName"]))
        emcy_cob, sync_cob = upload(bus, 0x1014, 0), upload(bus, 0x1005, 0)
        print("0x1014 (COB-ID EMCY) 0x%08X, 0x1005 (COB-ID SYNC) 0x%08X" % (emcy_cob, sync_cob),
              flush=True)
        if emcy_cob != 0x080 + NODE or sync_cob != 0x080:
            fail("0x1014 0x%X (expected 0x%X), 0x1005 0x%X (expected 0x080)" %
                 (emcy_cob, 0x080 + NODE, sync_cob))
        refused = download(bus, 0x1014, 0, 0x80000000 | (0x080 + NODE), 4)
        if refused != bytes([0x80, 0x14, 0x10, 0x00, 0x30, 0x00, 0x09, 0x06]):
            fail("0x1014 with bit 31 (EMCY off) answered %s, not abort 0x06090030" % refused.hex())
        warned = [l for l in open(log_path) if "identity." in l and "warn" in l]
        if warned:
            fail("identity warnings although the settings set it: %s" % warned)
        # The rate PDO's mapping, as a master reads it to configure its receive PDO.
        mapped = [upload(bus, 0x1A00, s) for s in range(upload(bus, 0x1A00, 0) + 1)]
        in_eds = [int(sections["1A00sub%X" % s]["DefaultValue"], 16) for s in range(len(mapped))]
        print("0x1A00 (TPDO1 mapping): %s" % " ".join("0x%08X" % m for m in mapped), flush=True)
        if mapped != in_eds or mapped[0] != 4:
            fail("0x1A00 %s, the EDS says %s" % (mapped, in_eds))

        answer = sdo(bus, [0x2B, 0x17, 0x10, 0x00, 200, 0, 0, 0])
        if answer != bytes([0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0]):
            fail("SDO download 0x1017 = 200 answered %s" % answer.hex())
        beats = collect_bus_time(bus, 2.5)
        beats = [(t, m) for t, m in beats if m.arbitration_id == 0x700 + NODE]
        if len(beats) < 5:
            fail("%d heartbeats in 2.5 s after setting 200 ms" % len(beats))
        for _, m in beats:
            if len(m.data) != 1 or m.data[0] != 5:
                fail("heartbeat %s: not one byte 05 (operational)" % bytes(m.data).hex())
        period_ms = (beats[-1][0] - beats[1][0]) / (len(beats) - 2) * 1000.0
        print("heartbeat: %d one-byte frames, mean period %.1f ms (set 200 ms by SDO)" %
              (len(beats), period_ms), flush=True)
        if not 100.0 <= period_ms <= 400.0:
            fail("heartbeat period %.1f ms, set to 200 ms" % period_ms)

        bus.set_filters(with_rates)
        seen = []
        if recv_until(bus, lambda m: m.arbitration_id == RATE_ID, 10, seen) is None:
            fail("no rate frames while operational")
        nmt(bus, 0x02)
        stopped = recv_until(bus, lambda m: m.arbitration_id == 0x700 + NODE and bytes(m.data) == b"\x04", 5, seen)
        if stopped is None:
            fail("no heartbeat saying stopped after NMT stop")
        before = [m for _, m in seen if m.arbitration_id == RATE_ID]
        last_counter = before[-1].data[6]
        quiet = collect_bus_time(bus, 1.0)
        during = [m for _, m in quiet if m.arbitration_id == RATE_ID]
        others = [m for _, m in quiet if m.arbitration_id not in (0x700 + NODE, 0x080 + NODE)]
        print("stopped: %d rate frames in 1 s after the 'stopped' heartbeat; PDOs (rate, "
              "diagnostic): %d" % (len(during), len(others)), flush=True)
        if during:
            fail("%d rate frames while stopped" % len(during))
        if others:
            fail("PDOs while stopped: %s" %
                 [hex(m.arbitration_id) for m in others[:5]])
        # Pre-operational (no SDO while stopped, CiA 301): still no PDO, and the counter's PDO
        # value object (0x2000 sub 3, mapped by 0x1A00 sub 3) reads the last counter sent, since
        # the counter waits.
        nmt(bus, 0x80)
        preop = []
        if recv_until(bus, lambda m: m.arbitration_id == 0x700 + NODE and bytes(m.data) == b"\x7f", 5,
                      preop) is None:
            fail("no heartbeat saying pre-operational after NMT enter pre-operational")
        if any(m.arbitration_id == RATE_ID for _, m in preop):
            fail("rate frames after NMT enter pre-operational")
        counter_object = upload(bus, 0x2000, 3)
        print("pre-operational: 0x2000 sub 3 (counter) = %d, last rate frame's %d" %
              (counter_object, last_counter), flush=True)
        if counter_object != last_counter:
            fail("0x2000 sub 3 = %d before start, the last rate frame's counter %d" %
                 (counter_object, last_counter))
        nmt(bus, 0x01)
        after = []
        recv_until(bus, lambda m: len([1 for x in after if x[1].arbitration_id == RATE_ID]) >= 200, 20, after)
        rates = [m for _, m in after if m.arbitration_id == RATE_ID]
        if len(rates) < 200:
            fail("only %d rate frames after NMT start" % len(rates))
        counters = [m.data[6] for m in rates]
        if counters[0] != (last_counter + 1) % 256:
            fail("first counter after start %d, last before stop %d" % (counters[0], last_counter))
        for a, b in zip(counters, counters[1:]):
            if b != (a + 1) % 256:
                fail("counter gap %d -> %d after start" % (a, b))
        print("started: %d rate frames, counter %d -> %d continuous (last before stop %d)" %
              (len(rates), counters[0], counters[-1], last_counter), flush=True)

        # --- transmission type 10: one rate frame per ten SYNCs ---
        expect_download(bus, 0x1800, 2, 10, 1)
        if upload(bus, 0x1800, 2) != 10:
            fail("0x1800 sub 2 does not read 10 after writing 10")
        collect_bus_time(bus, 1.0)  # what was sent before the change
        quiet_start = time.time()
        quiet = [m for t, m in collect_bus_time(bus, 0.5) if t >= quiet_start]
        if any(m.arbitration_id == RATE_ID for m in quiet):
            fail("rate frames without SYNC in transmission type 10")
        answers = []
        for batch in range(10):
            for k in range(10):
                if k == 9:
                    tenth_sent = time.time()
                bus.send(can.Message(arbitration_id=0x080, data=b"", is_extended_id=False))
                time.sleep(0.002)  # pacing only
            m = recv_until(bus, lambda m: m.arbitration_id == RATE_ID, 10)
            if m is None:
                fail("no rate frame after SYNCs %d-%d" % (10 * batch + 1, 10 * batch + 10))
            if m.timestamp < tenth_sent:
                fail("the rate frame of batch %d came before its tenth SYNC" % batch)
            answers.append(m)
        extra = [m for _, m in collect_bus_time(bus, 1.0) if m.arbitration_id == RATE_ID]
        counters = [m.data[6] for m in answers]
        print("transmission type 10: %d rate frames for 100 SYNCs (+%d after), counters %s" %
              (len(answers), len(extra), counters), flush=True)
        if extra:
            fail("%d rate frames more than one per ten SYNCs" % len(extra))
        for a, b in zip(counters, counters[1:]):
            if b != (a + 1) % 256:
                fail("counter gap %d -> %d in sync mode" % (a, b))

        # --- store (0x1010) and restore (0x1011) ---
        bus.set_filters(without_rates)
        before = settings_file_state(config)
        a = download(bus, 0x1010, 1, 0x12345678, 4)
        if a != bytes([0x80, 0x10, 0x10, 0x01, 0x20, 0x00, 0x00, 0x08]):
            fail("a wrong store signature answered %s, not abort 0x08000020" % a.hex())
        if settings_file_state(config) != before:
            fail("a refused store changed the settings file")
        expect_download(bus, 0x1010, 1, int.from_bytes(b"save", "little"), 4)
        ino, text = settings_file_state(config)
        leftovers = [n for n in os.listdir(work) if ".tmp" in n]
        print("store: settings file inode %d -> %d, %d bytes; temporary files left: %s" %
              (before[0], ino, len(text), leftovers), flush=True)
        if ino == before[0]:
            fail("the store rewrote the settings file in place (same inode), not atomically")
        if leftovers:
            fail("temporary files left by the store: %s" % leftovers)
        for line in ('mode = "sync"', "sync_every = 10", "heartbeat_period_ms = 200",
                     "serial_number = 4711", "node_id = %d" % NODE):
            if line not in text:
                fail("the stored settings file lacks %r:\n%s" % (line, text))
        expect_download(bus, 0x1011, 1, int.from_bytes(b"load", "little"), 4)
        restored = upload(bus, 0x1800, 2), upload(bus, 0x1017, 0), upload(bus, 0x1010, 1)
        print("restore: 0x1800 sub 2 = 0x%02X, 0x1017 = %d ms, 0x1010 sub 1 = %d" % restored,
              flush=True)
        if restored != (0xFF, 1000, 1):
            fail("after restore 0x1800 sub 2, 0x1017, 0x1010 sub 1 = %s, not (0xFF, 1000, 1)" %
                 (restored,))
        bus.set_filters(with_rates)
        if recv_until(bus, lambda m: m.arbitration_id == RATE_ID, 10) is None:
            fail("no rate frames after restoring the defaults (every_sample)")
        bus.set_filters(without_rates)
        collect_bus_time(bus, 0.5)  # the rate frames queued before the filter changed
        if settings_file_state(config)[1] != text:
            fail("the restore changed the settings file (only a store should)")
        expect_download(bus, 0x1010, 1, int.from_bytes(b"save", "little"), 4)
        text = settings_file_state(config)[1]
        if 'mode = "every_sample"' not in text or "heartbeat_period_ms = 1000" not in text:
            fail("the store after the restore did not save the defaults:\n" + text)

        # --- 0x1003: the EMCY history ---
        count = upload(bus, 0x1003, 0)
        codes = [upload(bus, 0x1003, s) for s in range(1, count + 1)]
        print("0x1003: %d EMCY codes recorded: %s" % (count, " ".join("0x%04X" % c for c in codes)),
              flush=True)
        if count > 8:
            fail("0x1003 sub 0 = %d, more than its 8 entries" % count)
        expect_download(bus, 0x1003, 0, 0, 1)
        if upload(bus, 0x1003, 0) != 0:
            fail("0x1003 not cleared by writing 0")

        # --- a new node id applies at NMT reset node, and at the Modbus restart command ---
        # A second daemon, with Modbus and without the gyro stream (the file the store wrote
        # has the command line's --no-modbus in it: a fresh one).
        daemon.terminate()
        daemon.wait(timeout=20)
        sim.terminate()
        sim.wait(timeout=20)
        with open(config, "w") as f:
            f.write("[can]\nnode_id = %d\n[modbus]\ntcp_port = %d\n" % (NODE, MODBUS_PORT))
        log2_path = os.path.join(work, "gyrogate-modbus.log")
        log2 = open(log2_path, "w")
        daemon = subprocess.Popen([gyrogate, "--config", config, "--device", link + "-none",
                                   "--can-interface", "vcan0"], stdout=log2, stderr=log2)
        if recv_until(bus, lambda m: m.arbitration_id == 0x700 + NODE and bytes(m.data) == b"\x00",
                      20) is None:
            fail("no boot-up of the second daemon: " + open(log2_path).read())
        end = time.monotonic() + 20
        while "Modbus TCP server listening" not in open(log2_path).read():
            if time.monotonic() > end:
                fail("the second daemon's Modbus server did not start: " + open(log2_path).read())
            time.sleep(0.05)
        log_path = log2_path
        modbus_write(0, 0xC0DE)  # unlock
        modbus_write(32, NEW_NODE)
        if upload(bus, 0x1014, 0) != 0x080 + NODE:
            fail("the node id changed before a reset")
        seen = []
        nmt(bus, 0x81)
        boot = recv_until(bus, lambda m: m.arbitration_id == 0x700 + NEW_NODE, 10, seen)
        if boot is None or bytes(boot.data) != b"\x00":
            fail("no boot-up on 0x%03X after NMT reset node with node id %d pending: %s" %
                 (0x700 + NEW_NODE, NEW_NODE, open(log_path).read()[-2000:]))
        SDO_NODE[0] = NEW_NODE
        emcy_new = upload(bus, 0x1014, 0)
        print("node id: boot-up 0x%03X [00] after NMT reset node; 0x1014 on 0x%03X = 0x%03X" %
              (boot.arbitration_id, 0x580 + NEW_NODE, emcy_new), flush=True)
        if emcy_new != 0x080 + NEW_NODE:
            fail("0x1014 of node %d is 0x%X" % (NEW_NODE, emcy_new))
        modbus_write(0, 0xC0DE)
        modbus_write(1, 6)  # restart
        again = recv_until(bus, lambda m: m.arbitration_id == 0x700 + NEW_NODE and
                           bytes(m.data) == b"\x00", 10)
        if again is None:
            fail("no boot-up after the Modbus restart command")
        print("Modbus restart command: boot-up 0x%03X [00]" % again.arbitration_id, flush=True)
    finally:
        daemon.terminate()
        daemon.wait(timeout=20)
        sim.terminate()
        sim.wait(timeout=20)
        bus.shutdown()
    print("CANopen master: all checks passed (SDO retries: %d)" % SDO_RETRIES[0], flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
