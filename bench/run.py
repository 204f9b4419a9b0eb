"""`make bench` driver: every benchmark part, side by side in one run.

    python bench/run.py --build BUILD_DIR [--parts coverage,env,pca,etd3,ab,train,...]

Each part is one module of bench/parts/ (PARTS below) with `part(ctx) ->
(results, markdown)`: it checks its fast path against its reference
(bench/references/) before timing, and its markdown replaces its block of
docs/performance.md between <!-- PART:begin --> and <!-- PART:end -->:
  coverage  parts/coverage.py: BUILD/bench/coverage_bench and
            parts/coverage_vs_numpy.py (NumPy agreement, speed-up, growth,
            vectorised against scalar kernels);
  env       parts/env.py: parts/env_agreement.py, then BUILD/bench/env_bench
            at one thread, the target row in three settings, and VectorEnv;
  pca       parts/pca_vs_sklearn.py;
  etd3      parts/etd3.py: references/etd3_update_torch.py --cpp
            BUILD/bench/etd3_update_bench at 1 thread, 2 threads and 2 threads
            with OMP_WAIT_POLICY=passive;
  ab        parts/ab.py: BUILD/bench/update_ab_bench, the agent's update
            against the same written with torch::nn, autograd and
            torch::optim::Adam;
  train     parts/train_loop.py (C++ trainer against the Python loop of
            references/train_loop_torch.py);
  scaling   parts/scaling.py (users, UAVs, map size, replay capacity);
  api       parts/api_overhead.py (UavRelayEnv.step against the binding's
            step against env_bench's C++ step);
  paper     parts/paper_scale.py (one update of each algorithm at 64 x 64
            against its bounds, short runs of configs/paper.yaml, the cost of
            the paper's experiment);
  import    parts/import_time.py (`import uavrelay` in fresh interpreters);
  vtrain    parts/vector_train.py (training steps per second on the quick
            preset, one core: train.num_envs 8 with fractional
            agent.updates_per_step and smaller networks against today's).
Every block starts with the machine: CPU, cores, the coverage kernel in use
and the CPU's best, the OpenBLAS core. With UAVRELAY_SIMD forcing a kernel
other than the CPU's best (make bench runs coverage,env,api again with
UAVRELAY_SIMD=avx2 on an AVX-512 CPU) the run writes its own blocks
(<!-- env@avx2:begin -->) and its own entry of bench/results.json
(kernel_runs.avx2). Then bench/results.json (every part's last result and
the target verdicts of bench/targets.py) and the `targets` block.

About 15 minutes in all on 2 idle cores: the paper part (about 6 minutes)
and the etd3 part (about 2.5 minutes) are the longest.
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import common  # noqa: E402  (bench/common.py)
from parts.etd3 import ETD3_SHAPES  # noqa: E402

DOC = common.ROOT / "docs" / "performance.md"
RESULTS_JSON = HERE / "results.json"
# Part name -> its module, in the order a run takes them.
PARTS = {"coverage": "parts.coverage", "env": "parts.env", "pca": "parts.pca_vs_sklearn",
         "etd3": "parts.etd3", "ab": "parts.ab", "train": "parts.train_loop",
         "scaling": "parts.scaling", "api": "parts.api_overhead", "paper": "parts.paper_scale",
         "import": "parts.import_time", "vtrain": "parts.vector_train"}


@dataclass
class Context:
    """What a part's `part(ctx)` gets: the run's options and its header line."""
    build: Path
    min_time: float
    no_cpp: bool
    command: str
    args: argparse.Namespace
    last_run: dict

    def measured(self, raw: str) -> str:
        """The opening line of a block: date, machine, commit, command, raw data."""
        m = self.last_run
        return (f"Measured {m['date']} on {m['nproc']} cores ({m['cpu_model']}), "
                f"commit `{m['commit']}`, command `{self.command}`. Raw data: {raw}.\n\n")


def kernel_tag(machine: dict) -> str:
    """"" when the coverage kernel in use is the CPU's best; "@avx2" (say) when
    UAVRELAY_SIMD forced another: the run then writes its own blocks
    (<!-- env@avx2:begin -->) and its own entry of bench/results.json."""
    if machine["simd_kernel"] == machine["best_simd_kernel"]:
        return ""
    return "@" + machine["simd_kernel"]


def machine_line(machine: dict) -> str:
    """The CPU and kernels every figure names."""
    return (f"{machine['nproc']} cores ({machine['cpu_model']}), coverage kernel "
            f"`{machine['simd_kernel']}` (best on this CPU: `{machine['best_simd_kernel']}`), "
            f"OpenBLAS core `{machine['blas_core'] or 'unknown'}`, {machine['platform']}")


def update_doc(block: str, name: str, heading: str, machine: dict) -> None:
    """Replaces the block `name` of docs/performance.md (appended under
    `heading` when missing); the block opens with the machine line."""
    tag = kernel_tag(machine)
    begin, end = f"<!-- {name}{tag}:begin -->", f"<!-- {name}{tag}:end -->"
    if tag:
        heading += f" ({tag[1:]} kernel forced)"
    block = f"Machine: {machine_line(machine)}.\n\n" + block
    text = DOC.read_text() if DOC.exists() else "# Performance\n"
    new_block = f"{begin}\n{block}{end}"
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        _, tail = rest.split(end, 1)
        text = head + new_block + tail
    else:
        text = text.rstrip() + f"\n\n{heading}\n\n" + new_block + "\n"
    DOC.parent.mkdir(parents=True, exist_ok=True)
    DOC.write_text(text)
    print(f"  updated {DOC}")


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description="Run the benchmarks (make bench).")
    parser.add_argument("--build", required=True, type=Path,
                        help="CMake build tree holding bench/coverage_bench")
    parser.add_argument("--min-time", type=float, default=0.05,
                        help="--benchmark_min_time of coverage_bench, seconds")
    parser.add_argument("--no-cpp", action="store_true",
                        help="skip the Google Benchmark programs (and the parts that need them)")
    parser.add_argument("--no-doc", action="store_true",
                        help="do not rewrite docs/performance.md")
    parser.add_argument("--parts", default=",".join(PARTS),
                        help="comma-separated subset of " + ",".join(PARTS) +
                             "; none: only the target verdicts from bench/results.json")
    parser.add_argument("--etd3-seconds", type=float, default=1.5,
                        help="etd3: minimum measuring time per shape and side, seconds")
    parser.add_argument("--etd3-repeats", type=int, default=1,
                        help="etd3: rounds over the shapes (best round reported)")
    parser.add_argument("--etd3-threads", default="1,2,2:passive",
                        help="etd3: thread counts, comma-separated; N:passive runs both "
                             "sides with OMP_WAIT_POLICY=passive")
    parser.add_argument("--etd3-shapes", default=ETD3_SHAPES,
                        help="etd3: shapes of bench/cpp/etd3_update_bench.cpp "
                             "(raw16,pca16,stack16,raw32,pca32,stack32)")
    args = parser.parse_args(argv)
    args.part_list = [p for p in args.parts.split(",") if p]
    if args.part_list == ["none"]:  # only the verdicts, from bench/results.json
        args.part_list = []
    elif not args.part_list or any(p not in PARTS for p in args.part_list):
        parser.error(f"--parts: choose from {','.join(PARTS)} (or none: only the targets "
                     f"from bench/results.json), got {args.parts!r}")
    return args


def write_targets(everything: dict, record: dict, machine: dict, no_doc: bool) -> None:
    """The verdicts of bench/targets.py into bench/results.json and the `targets` block."""
    import targets  # bench/targets.py

    tag = kernel_tag(machine)
    record["targets"] = targets.evaluate(record["parts"])
    RESULTS_JSON.write_text(json.dumps(everything, indent=1) + "\n")
    print(f"  wrote {RESULTS_JSON}")
    if no_doc:
        return
    lr = record["last_run"]
    measured = sorted({record["parts"][p + "_measured"]["commit"] for p in PARTS
                       if p + "_measured" in record["parts"]})
    where = "bench/results.json" + (f", kernel_runs.{tag[1:]}" if tag else "")
    head = (f"From `{where}`, last written {lr['date']} by `{lr['command']}` "
            f"with the coverage kernel `{lr['simd_kernel']}`; parts measured at commit(s) "
            + ", ".join(f"`{c}`" for c in measured) + ". Each part's section below gives "
            "its own date, command and raw data.")
    rows = record["targets"]
    if tag:  # only what this run measured
        rows = [r for r in rows if r["measured"] is not None]
    # The machine line of the run that last measured, not of a `--parts none` run.
    update_doc(targets.render(rows, head), "targets", "## Targets", lr)


def main(argv=None) -> int:
    args = parse_args(argv)
    t0 = time.perf_counter()
    common.RESULTS.mkdir(parents=True, exist_ok=True)
    command = "python bench/run.py " + " ".join(argv if argv is not None else sys.argv[1:])
    machine = common.machine(command=command)
    tag = kernel_tag(machine)
    print("bench/run.py on " + machine_line(machine), flush=True)
    # bench/results.json keeps the last result of every part; this run replaces
    # the parts it runs. A run with a forced kernel (UAVRELAY_SIMD) keeps its
    # own record under "kernel_runs".
    everything = json.loads(RESULTS_JSON.read_text()) if RESULTS_JSON.exists() else {}
    record = everything
    if tag:
        record = everything.setdefault("kernel_runs", {}).setdefault(tag[1:], {})
    record.setdefault("parts", {})
    if args.part_list or "last_run" not in record:
        record["last_run"] = machine
    elapsed = record.setdefault("part_seconds", {})
    ctx = Context(args.build, args.min_time, args.no_cpp, command, args, record["last_run"])
    for name, module_name in PARTS.items():
        if name not in args.part_list:
            continue
        module = importlib.import_module(module_name)
        if module.NEEDS_CPP and args.no_cpp:
            continue
        t_part = time.perf_counter()
        data, block = module.part(ctx)
        record["parts"][name] = data
        record["parts"][name + "_measured"] = record["last_run"]
        elapsed[name] = time.perf_counter() - t_part
        # Kept part by part, so that a later part's failure loses nothing.
        RESULTS_JSON.write_text(json.dumps(everything, indent=1) + "\n")
        if not args.no_doc:
            update_doc(block, name, module.TITLE, machine)
    write_targets(everything, record, machine, args.no_doc)
    print(f"bench/run.py: done in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
