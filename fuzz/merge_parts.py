#!/usr/bin/env python3
"""Fuzz `vbi merge` with forged part files (issue 29): the end-to-end target.

Two genuine parts of one Example 1 study (128 samples, 0..64 and 64..128) are written
once. Each input mutates one of their files (part.json, part_samples.csv,
part_envelope.bin or manifest.json) of one part, reseals the manifest (so that the
hash check does not stop the forgery at the door) unless the manifest itself was the
file mutated, and runs `vbi merge`. A finding is an exit code other than 0 or 2 (bad
input), "panicked" on stderr, a merge that takes more than 20 s, or a refusal that
leaves an output directory behind.

    python3 fuzz/merge_parts.py SECONDS [SEED]    (VBI: the binary, default target/release/vbi)

Prints the counts of each outcome; exit code 1 if there was a finding (its inputs are
kept under fuzz/artifacts/merge/).
"""

import hashlib
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VBI = os.environ.get("VBI", os.path.join(ROOT, "target", "release", "vbi"))
FILES = ["part.json", "part_samples.csv", "part_envelope.bin", "manifest.json"]
EXTREMES = [b"0", b"-1", b"1e308", b"-1e308", b"NaN", b"inf", b"18446744073709551616", b"9223372036854775807",
            b"1152921504606846976", b"\"\"", b"null", b"[]", b"{}", b"true", b"\"\\u0000\"", b"64", b"128", b"1e-300"]


def sha(data):
    return hashlib.sha256(data).hexdigest()


def reseal(part, name, data):
    with open(os.path.join(part, "manifest.json")) as f:
        manifest = json.load(f)
    manifest.setdefault("file_sha256", {})[name] = sha(data)
    manifest.setdefault("file_bytes", {})[name] = len(data)
    with open(os.path.join(part, "manifest.json"), "w") as f:
        json.dump(manifest, f)


def mutate(rng, data):
    data = bytearray(data)
    for _ in range(1 + rng.randrange(4)):
        op = rng.randrange(8)
        n = len(data)
        if op == 0 and n:  # flip a byte
            data[rng.randrange(n)] = rng.randrange(256)
        elif op == 1 and n:  # printable byte
            data[rng.randrange(n)] = 32 + rng.randrange(95)
        elif op == 2:  # insert an extreme token
            at = rng.randrange(n + 1)
            data[at:at] = rng.choice(EXTREMES)
        elif op == 3 and n:  # replace a number-looking run with an extreme
            at = rng.randrange(n)
            end = at
            while end < n and chr(data[end]) in "0123456789.-+eE":
                end += 1
            data[at:max(end, at + 1)] = rng.choice(EXTREMES)
        elif op == 4 and n:  # delete a range
            at = rng.randrange(n)
            del data[at:at + 1 + rng.randrange(64)]
        elif op == 5 and n:  # duplicate a range
            at = rng.randrange(n)
            piece = data[at:at + 1 + rng.randrange(256)]
            data[at:at] = piece
        elif op == 6:  # truncate
            del data[rng.randrange(n + 1):]
        else:  # a long run
            at = rng.randrange(n + 1)
            data[at:at] = bytes([rng.randrange(256)]) * rng.choice([10, 1000, 100000])
    return bytes(data)


def mutate_json(rng, data):
    """Set one key of part.json to an extreme or odd value (structure-aware)."""
    try:
        meta = json.loads(data)
    except ValueError:
        return mutate(rng, data)
    if not isinstance(meta, dict) or not meta:
        return mutate(rng, data)
    key = rng.choice(list(meta))
    meta[key] = rng.choice([0, -1, 2**60, 2**64, 1e308, None, "", "x" * rng.choice([1, 300, 100000]), [0, 64],
                            [64, 0], [0, 2**63], {"a": 1}, True, "\u0000\u001b[2J", float(rng.randrange(200)),
                            rng.randrange(300)])
    return json.dumps(meta).encode()


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 60.0
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    rng = random.Random(seed)
    work = tempfile.mkdtemp(prefix="vbi-fuzz-merge-")
    genuine = []
    for name, rng_range in [("p0", "0..64"), ("p1", "64..128")]:
        out = os.path.join(work, name)
        subprocess.run([VBI, "run", "example1", "--samples", "128", "--sample-range", rng_range, "--quiet",
                        "--out", out], check=True)
        genuine.append(out)
    counts = {}
    findings = 0
    artifacts = os.path.join(ROOT, "fuzz", "artifacts", "merge")
    start = time.time()
    inputs = 0
    while time.time() - start < seconds:
        inputs += 1
        trial = os.path.join(work, "trial")
        shutil.rmtree(trial, ignore_errors=True)
        parts = [os.path.join(trial, "p0"), os.path.join(trial, "p1")]
        for g, p in zip(genuine, parts):
            shutil.copytree(g, p)
        victim = rng.choice(parts)
        name = rng.choice(FILES)
        path = os.path.join(victim, name)
        with open(path, "rb") as f:
            data = f.read()
        forged = mutate_json(rng, data) if name == "part.json" and rng.random() < 0.6 else mutate(rng, data)
        with open(path, "wb") as f:
            f.write(forged)
        if name != "manifest.json" and rng.random() < 0.9:
            try:
                reseal(victim, name, forged)
            except (ValueError, OSError):
                pass
        out = os.path.join(trial, "merged")
        begin = time.time()
        try:
            r = subprocess.run([VBI, "merge", parts[0], parts[1], "--out", out, "--quiet"], capture_output=True,
                               timeout=20)
            code, err = r.returncode, r.stderr.decode("utf-8", "replace")
        except subprocess.TimeoutExpired:
            code, err = "timeout", ""
        took = time.time() - begin
        outcome = {0: "merged", 2: "refused (exit 2)"}.get(code, f"exit {code}")
        bad = code not in (0, 2) or "panicked" in err or (code == 2 and os.path.exists(out)) or took > 20
        if bad:
            findings += 1
            outcome = "FINDING " + outcome
            keep = os.path.join(artifacts, f"finding-{inputs}")
            os.makedirs(artifacts, exist_ok=True)
            shutil.copytree(trial, keep, dirs_exist_ok=True)
            with open(os.path.join(keep, "stderr.txt"), "w") as f:
                f.write(err)
        counts[outcome] = counts.get(outcome, 0) + 1
    elapsed = time.time() - start
    shutil.rmtree(work, ignore_errors=True)
    print(f"merge_parts: {elapsed:.0f} s, {inputs} inputs ({inputs / elapsed:.1f}/s), seed {seed}")
    for outcome, n in sorted(counts.items()):
        print(f"  {outcome}: {n}")
    print(f"  findings: {findings}")
    sys.exit(1 if findings else 0)


if __name__ == "__main__":
    main()
