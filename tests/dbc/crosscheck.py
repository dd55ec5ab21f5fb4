#!/usr/bin/python3
"""Decode captured CAN frames with an independent decoder driven by firmware_iface/pa10.dbc
(Debian's python3-canmatrix) and compare every signal with the C++ decoder's output.

    crosscheck.py PA10_DBC CAPTURE.log CPP_DECODED.jsonl

CAPTURE.log is `candump -L` text; CPP_DECODED.jsonl is `pa10_frame_decode decode CAPTURE.log`.
Exit 0 when every frame decodes to the same signals and values; prints a summary either way.
"""
import json
import sys

import canmatrix.formats


def load_capture(path):
    frames = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line or "#" not in line:
                continue
            ident, data = line.split()[-1].split("#")
            # candump: 3 hex digits for an 11-bit identifier, 8 for a 29-bit one
            frames.append((n, int(ident, 16), len(ident) == 8, bytes.fromhex(data)))
    return frames


def main():
    dbc, capture, cpp = sys.argv[1:4]
    db = canmatrix.formats.loadp_flat(dbc)
    frames = load_capture(capture)
    with open(cpp) as f:
        expected = [json.loads(l) for l in f if l.strip()]
    if len(frames) != len(expected):
        print(f"FAIL: {capture}: {len(frames)} frames, the C++ decoder gave {len(expected)}")
        return 1
    bad = 0
    checked = 0
    rejected = 0
    per_id = {}
    for (line, ident, extended, data), exp in zip(frames, expected):
        if exp["id"] != ident:
            print(f"FAIL: {capture}:{line}: id {ident:#x}, C++ says {exp['id']:#x}")
            bad += 1
            continue
        fr = db.frame_by_id(canmatrix.ArbitrationId(ident, extended=extended))
        if fr is None:
            print(f"FAIL: {capture}:{line}: id {ident:#05x} is not in {dbc}")
            bad += 1
            continue
        if len(data) != fr.size:
            # Both must reject it: the DBC by its length, the C++ decoder by expected_dlc().
            if exp.get("rejected") != "dlc":
                print(f"FAIL: {capture}:{line}: {fr.name} has {len(data)} bytes, the DBC says {fr.size}, C++ decoded it")
                bad += 1
            else:
                rejected += 1
            continue
        if exp.get("rejected"):
            print(f"FAIL: {capture}:{line}: C++ rejected a frame the DBC accepts")
            bad += 1
            continue
        decoded = fr.decode(data)
        got = {name: float(sig.phys_value) for name, sig in decoded.items()}
        want = exp["signals"]
        if set(got) != set(want):
            print(f"FAIL: {capture}:{line}: {fr.name}: DBC signals {sorted(got)}, C++ fields {sorted(want)}")
            bad += 1
            continue
        for name, v in want.items():
            tol = 1e-12 * max(1.0, abs(v))
            if abs(got[name] - float(v)) > tol:
                print(f"FAIL: {capture}:{line}: {fr.name}.{name}: DBC {got[name]!r}, C++ {v!r}")
                bad += 1
            checked += 1
        per_id[fr.name] = per_id.get(fr.name, 0) + 1
    print(f"dbc crosscheck {capture}: {len(frames)} frames, {checked} signals compared, "
          f"{rejected} frames of the wrong length rejected by both, {bad} mismatches")
    for name in sorted(per_id):
        print(f"  {name}: {per_id[name]} frames")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
