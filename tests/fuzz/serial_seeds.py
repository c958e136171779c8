#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_serial_replies: whole sessions of device replies, in the
target's format (byte 0 the backend, then [n][n bytes] per read), that drive each backend
through opening, moves and readings, so the fuzzer starts from deep states. Run it from the
repository root after changing a protocol or the session the target plays."""
import os
import struct

OUT = "tests/data/fuzz/fuzz_serial_replies"
XON, XOFF = b"\x11", b"\x13"


def script(backend, replies):
    out = bytes([backend])
    for r in replies:
        assert len(r) < 256
        out += bytes([len(r)]) + r
    return out


def jena(travel_max="80.000", stat="152", split=False, hold=False, error=None):
    ack = [XON]
    replies = ack * 6
    for ch in range(3):
        replies += [b"dspclmin,%d,0.000\r" % ch + XON,
                    b"dspclmax,%d,%s\r" % (ch, travel_max.encode()) + XON,
                    b"stat,%d,%s\r" % (ch, stat.encode()) + XON]
    measure = b"aw,40.000,40.000,40.000\r" + XON
    replies.append(measure)
    for k in range(12):
        if k % 4 == 3:
            continue  # the NaN target sends nothing
        replies.append((XOFF + XON + XON) if hold else XON)
        if error is not None and k == 5:
            replies[-1] = b"ErrorCode,%d\r" % error + XON
        if split:
            replies += [measure[:7], measure[7:]]
        else:
            replies.append(measure)
    return script(0, replies)


def pi(travel_max="100.000000", err_at=None):
    def axes(value):
        return b"1=%s \n2=%s \n3=%s\n" % (value, value, value)
    replies = [b"0\n", axes(b"1"), axes(b"0.000000"), axes(travel_max.encode())]
    position = axes(b"50.000000")
    replies.append(position)
    for k in range(12):
        if k % 4 == 3:
            continue
        replies.append(b"7\n" if k == err_at else b"0\n")
        replies.append(position)
    return script(1, replies)


def haply(angle1_deg=120.0, angle2_deg=60.0, device_id=5, partial=False):
    frame = bytes([device_id]) + struct.pack("<ff", angle2_deg, angle1_deg)
    replies = [frame]
    for k in range(12):
        replies.append(frame)  # read
        if k % 4 != 3:
            replies.append(frame[:4] if partial and k == 6 else frame)  # set_force
    return script(2, replies)


SEEDS = {
    "jena-session": jena(),
    "jena-split-replies": jena(split=True),
    "jena-xoff-hold": jena(hold=True),
    "jena-error-code": jena(error=18),
    "jena-no-remote": jena(stat="24"),
    "jena-huge-travel": jena(travel_max="1e300"),
    "pi-session": pi(),
    "pi-gcs-error": pi(err_at=5),
    "pi-empty-travel": pi(travel_max="0.000000"),
    "haply-session": haply(),
    "haply-singular": haply(angle1_deg=180.0, angle2_deg=0.0),
    "haply-wrong-id": haply(device_id=6),
    "haply-partial": haply(partial=True),
}

os.makedirs(OUT, exist_ok=True)
for name, data in SEEDS.items():
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)
print(f"{len(SEEDS)} seeds in {OUT}")
