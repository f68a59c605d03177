"""vbi.run(example1, samples=N) against `vbi run examples/example1.toml --samples N`,
interleaved (a benchmark, not a test).

Wall time of the whole call (parse, eigen-solve, step plan, sample 0, the samples, the
results as Python objects) against the whole process; and the Monte Carlo part alone,
as the difference between N samples and 2 samples in each.

    python crates/vbi-py/bench/run_vs_cli.py [--cli target/release/vbi] [--samples 10000] [--repeat 7]
"""

import argparse
import statistics
import subprocess
import time
from pathlib import Path

import vbi

ROOT = Path(__file__).resolve().parents[3]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", default=str(ROOT / "target" / "release" / "vbi"))
    parser.add_argument("--samples", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    scenario_file = ROOT / "examples" / "example1.toml"
    scenario = vbi.Scenario.from_file(scenario_file)

    def python(n: int) -> float:
        t = time.perf_counter()
        vbi.run(scenario, samples=n)
        return time.perf_counter() - t

    def cli(n: int) -> float:
        t = time.perf_counter()
        subprocess.run([args.cli, "run", str(scenario_file), "--samples", str(n), "--quiet"],
                       check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - t

    python(200)
    cli(200)
    times = {k: [] for k in ("py", "py2", "cli", "cli2")}
    for _ in range(args.repeat):
        times["py"].append(python(args.samples))
        times["cli"].append(cli(args.samples))
        times["py2"].append(python(2))
        times["cli2"].append(cli(2))
    best = {k: min(v) for k, v in times.items()}
    med = {k: statistics.median(v) for k, v in times.items()}
    n = args.samples
    print(f"whole call, {n} samples: python best {best['py']:.3f} s median {med['py']:.3f} s; "
          f"vbi run best {best['cli']:.3f} s median {med['cli']:.3f} s")
    mc_py = med["py"] - med["py2"]
    mc_cli = med["cli"] - med["cli2"]
    print(f"Monte Carlo part (median N − median 2): python {mc_py:.3f} s, vbi run {mc_cli:.3f} s, "
          f"ratio {mc_py / mc_cli:.3f}")


if __name__ == "__main__":
    main()
