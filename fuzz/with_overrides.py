#!/usr/bin/env python3
"""Fuzz the Python package's `Scenario.with_overrides` and `vbi.run`'s `samples`/`seed`
arguments with hostile values (issue 29: a self-referential list killed the interpreter).

Each input is one override `{key: value}`: a real scenario key or a random one, with a
random value (nested lists and dicts up to 12 000 deep, cycles, huge and negative
integers, NaN, infinities, long strings, bytes, objects of other types). A finding is
any outcome other than success or `vbi.ScenarioError` (an exception of another type, or
the interpreter dying: the input being tried is written to
fuzz/artifacts/with_overrides/last.txt before each call).

    python fuzz/with_overrides.py SECONDS [SEED]   (with the package installed, e.g. target/py-venv)
"""

import math
import os
import random
import sys
import time

import vbi

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KEYS = [
    "bridge.spans", "bridge.modes", "bridge.E", "bridge.I", "bridge.mass_per_length", "bridge.damping",
    "bridge.bearing_stiffness", "bridge.elements_per_span", "bridge.supports", "bridge.segments",
    "vehicle.model", "vehicle.entry_state", "vehicle.contact", "vehicle.load_transfer", "vehicle.parameters.ms",
    "motion.initial_speed", "motion.acceleration", "motion.start", "motion.max_speed", "motion.braking",
    "motion.hold_after_stop", "motion.duration", "solver.time_step", "solver.beta", "solver.gamma",
    "road.class", "road.coefficient", "road.samples", "road.seed", "road.input", "road.cutoff", "road.n_min",
    "road.grid_step", "road.trailing", "road.analysis", "output.probes", "name", "sweep.motion.initial_speed",
    "vehicles", "run.duration",
]


class Odd:
    def __repr__(self):
        return "Odd()"


def value(rng, depth=0):
    kind = rng.randrange(16 if depth < 3 else 9)
    if kind == 0:
        return rng.choice([0, 1, -1, 2**63 - 1, 2**63, -2**63 - 1, 2**64, 2**200, -2**200, 10**4000])
    if kind == 1:
        return rng.choice([0.0, -0.0, 1e-300, 1e308, -1e308, math.nan, math.inf, -math.inf, 5e-324, 10.0, 0.005])
    if kind == 2:
        return rng.choice(["", "x" * rng.choice([1, 200, 100000]), "\u0000", "\u001b[2J", "C", "stationary",
                           "linear", "unilateral", "exact", "é" * 50, "\ud800" if rng.random() < 0.1 else "ok"])
    if kind == 3:
        return rng.choice([True, False, None])
    if kind == 4:
        return rng.choice([b"bytes", bytearray(b"x"), Odd(), object(), {1, 2}, (1.0, 2.0), 1j])
    if kind == 5:
        return [rng.uniform(-1e3, 1e3) for _ in range(rng.choice([0, 1, 3, 10000]))]
    if kind == 6:
        deep = [1.0]
        for _ in range(rng.choice([10, 1000, 12000])):
            deep = [deep]
        return deep
    if kind == 7:
        deep = {"x": 1.0}
        for _ in range(rng.choice([10, 1000, 12000])):
            deep = {"x": deep}
        return deep
    if kind == 8:
        looped = [1.0]
        looped.append(looped)
        return looped if rng.random() < 0.5 else {"a": looped}
    if kind < 12:
        return [value(rng, depth + 1) for _ in range(rng.randrange(4))]
    return {rng.choice(["a", "initial_speed", "from", "", "x" * 300, 1, None]): value(rng, depth + 1)
            for _ in range(rng.randrange(4))}


def key(rng):
    if rng.random() < 0.8:
        return rng.choice(KEYS)
    return rng.choice(["", ".", "bridge.", "..x", "bridge.spans[0]", "a" * 100000, "road.seed.x", "\u0000", 5, None])


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 60.0
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    rng = random.Random(seed)
    artifacts = os.path.join(ROOT, "fuzz", "artifacts", "with_overrides")
    os.makedirs(artifacts, exist_ok=True)
    last = os.path.join(artifacts, "last.txt")
    base = vbi.Scenario.example("example1")
    counts = {}
    findings = []
    start = time.time()
    inputs = 0
    while time.time() - start < seconds:
        inputs += 1
        k, v = key(rng), value(rng)
        target = rng.randrange(10)
        with open(last, "w") as f:
            f.write(f"seed {seed}, input {inputs}, target {target}: key {k!r:.200}, value {type(v).__name__}\n")
        try:
            if target == 0:
                vbi.wheel_inputs(base, seed=v)
            elif target == 1:
                vbi.run(base, samples=v, seed=1)
            else:
                s = base.with_overrides({k: v})
                _ = s.effective_text
            outcome = "accepted"
        except vbi.ScenarioError as e:
            outcome = "ScenarioError"
            if not isinstance(e, ValueError) or len(str(e)) > 20000:
                findings.append((k, type(v).__name__, f"ScenarioError of {len(str(e))} characters"))
        except Exception as e:  # noqa: BLE001 - anything else is a finding
            outcome = f"FINDING {type(e).__name__}"
            findings.append((k, type(v).__name__, f"{type(e).__name__}: {str(e)[:200]}"))
        counts[outcome] = counts.get(outcome, 0) + 1
    elapsed = time.time() - start
    os.remove(last)
    print(f"with_overrides: {elapsed:.0f} s, {inputs} inputs ({inputs / elapsed:.0f}/s), seed {seed}")
    for outcome, n in sorted(counts.items()):
        print(f"  {outcome}: {n}")
    print(f"  findings: {len(findings)}")
    shown = {}
    for k, kind, what in findings:
        shown.setdefault(what[:120], (repr(k)[:60], kind))
    for what, (k, kind) in list(shown.items())[:20]:
        print(f"  FINDING {what} (key {k}, value {kind})")
    sys.exit(1 if findings else 0)


if __name__ == "__main__":
    main()
