#!/usr/bin/python3
"""Bounded soak of the whole stack (issue 17 point 9): hundreds of tasks and world cycles, each service's RSS.

Starts the five services with tools/stack.sh (sim cell, loopback only), then alternates
  - sim tasks through the orchestrator's ExecuteTask (families and seeds in turn, --concurrency in flight),
  - world cycles on the arm gateway (CreateWorld -> ResetWorld -> Capture -> DeleteWorld),
and after every --sample-every tasks reads each process's resident set (VmRSS in /proc/<pid>/status).

    tools/soak/soak.py --build-dir build --tasks 200 --world-cycles 200 --out results/soak/soak.json
    tools/soak/soak.py --build-dir build --tasks 6 --world-cycles 6 --sample-every 2 --out /tmp/soak.json

Output JSON: {"machine", "command", "tasks", "world_cycles", "wall_s", "task_outcomes": {status: count},
"errors": [...first 20], "samples": [{"tasks_done", "world_cycles_done", "rss_mb": {process: MB}}],
"growth": {process: {"first_mb", "after_warmup_mb", "last_mb", "peak_mb", "growth_after_warmup_mb",
"mb_per_100_tasks"}}}. Warm-up is the first --warmup-fraction of the samples (caches, model loads, the
allocator's arenas). --max-growth-mb M exits 1 when a process grew more than M after warm-up; --require-all-succeeded exits 1
unless every task SUCCEEDED and every world cycle and RSS read worked (ctest tools.soak_smoke).

Every phase is bounded: --time-limit-s for the whole run (what is done by then is reported), per-call
deadlines, stack start-up and stop timeouts.
"""
import argparse
import concurrent.futures
import json
import os
import platform
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "clients", "python"))

import grpc  # noqa: E402

from exs2d_client import load_stubs  # noqa: E402

FAMILIES = ["blocks-in-bowls", "stack-blocks-in-zone", "symmetric-letters", "assemble-kit"]


def read_addresses(run_dir):
    addresses = {}
    with open(os.path.join(run_dir, "addresses.env")) as f:
        for line in f:
            line = line.strip()
            if "=" in line and not line.startswith("#"):
                key, value = line.split("=", 1)
                addresses[key] = value.strip().strip('"')
    return addresses


def read_pids(run_dir):
    pids = {}
    with open(os.path.join(run_dir, "pids")) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 2:
                name = parts[0]
                while name in pids:  # grounding replicas
                    name += "+"
                pids[name] = int(parts[1])
    return pids


def rss_mb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def run_task(stubs, stub, family, seed, deadline_s):
    pb = stubs.orchestrator_pb2
    split = pb.SimEpisode.DESCRIPTOR.fields_by_name["split"].enum_type.values_by_name["TASK_SPLIT_EVAL"].number
    request = pb.ExecuteTaskRequest(sim_episode=pb.SimEpisode(family=family, seed=seed, split=split))
    status, message = "NO_FINISH", ""
    for response in stub.ExecuteTask(request, timeout=deadline_s):
        if response.event.HasField("finished"):
            status = pb.TaskStatus.Name(response.event.finished.status)
            message = response.event.finished.status_message
    return status, message


def world_cycle(stubs, arm, family, seed, deadline_s):
    pb = stubs.arm_pb2
    created = arm.CreateWorld(pb.CreateWorldRequest(), timeout=deadline_s)
    try:
        arm.ResetWorld(pb.ResetWorldRequest(world_id=created.world_id, family=family, seed=seed,
                                            split=pb.TASK_SPLIT_EVAL), timeout=deadline_s)
        arm.Capture(pb.CaptureRequest(world_id=created.world_id), timeout=deadline_s)
    finally:
        arm.DeleteWorld(pb.DeleteWorldRequest(world_id=created.world_id), timeout=deadline_s)


def growth(samples, warmup_fraction):
    out = {}
    names = sorted({name for s in samples for name in s["rss_mb"]})
    warm = min(len(samples) - 1, max(0, int(len(samples) * warmup_fraction)))
    for name in names:
        series = [(s["tasks_done"], s["rss_mb"].get(name)) for s in samples if s["rss_mb"].get(name) is not None]
        if not series:
            continue
        after = [v for t, v in series[warm:]]
        tasks_span = series[-1][0] - series[min(warm, len(series) - 1)][0]
        grown = series[-1][1] - after[0]
        out[name] = {
            "first_mb": round(series[0][1], 1),
            "after_warmup_mb": round(after[0], 1),
            "last_mb": round(series[-1][1], 1),
            "peak_mb": round(max(v for _, v in series), 1),
            "growth_after_warmup_mb": round(grown, 1),
            "mb_per_100_tasks": round(100.0 * grown / tasks_span, 2) if tasks_span > 0 else None,
        }
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    parser.add_argument("--tasks", type=int, default=200)
    parser.add_argument("--world-cycles", type=int, default=200)
    parser.add_argument("--concurrency", type=int, default=2)
    parser.add_argument("--sample-every", type=int, default=10, help="tasks between RSS samples")
    parser.add_argument("--warmup-fraction", type=float, default=0.2)
    parser.add_argument("--time-limit-s", type=float, default=3600.0)
    parser.add_argument("--task-deadline-s", type=float, default=300.0)
    parser.add_argument("--max-growth-mb", type=float, default=None)
    parser.add_argument("--require-all-succeeded", action="store_true",
                        help="exit 1 unless every task SUCCEEDED, every world cycle worked and every process "
                             "had its RSS read in every sample")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    for name, value, low, high in [("--tasks", args.tasks, 0, 100000), ("--world-cycles", args.world_cycles, 0, 100000),
                                   ("--concurrency", args.concurrency, 1, 16),
                                   ("--sample-every", args.sample_every, 1, 100000)]:
        if not low <= value <= high:
            parser.error(f"{name}: {value} is outside [{low}, {high}]")
    if not 0.0 <= args.warmup_fraction < 1.0:
        parser.error("--warmup-fraction: must be in [0, 1)")

    stubs = load_stubs()
    run_dir = tempfile.mkdtemp(prefix="exs2d-soak-")
    stack = os.path.join(ROOT, "tools", "stack.sh")
    subprocess.run([stack, "start", args.build_dir, run_dir, "--timeout", "120"], check=True)
    started = time.monotonic()
    result = {"machine": {"cpus": os.cpu_count(), "platform": platform.platform(),
                          "load_average_start": os.getloadavg()},
              "command": " ".join(sys.argv), "tasks": 0, "world_cycles": 0, "task_outcomes": {}, "errors": [],
              "samples": []}
    lock = threading.Lock()
    try:
        addresses = read_addresses(run_dir)
        pids = read_pids(run_dir)
        orchestrator = stubs.orchestrator_pb2_grpc.OrchestratorServiceStub(
            grpc.insecure_channel(addresses["EXS2D_ADDRESS"]))
        arm = stubs.arm_pb2_grpc.ArmGatewayServiceStub(grpc.insecure_channel(addresses["EXS2D_ARM_GATEWAY_ADDRESS"]))

        def sample():
            result["samples"].append({"tasks_done": result["tasks"], "world_cycles_done": result["world_cycles"],
                                      "rss_mb": {name: rss_mb(pid) for name, pid in pids.items()}})

        def record_error(what, error):
            with lock:
                if len(result["errors"]) < 20:
                    result["errors"].append(f"{what}: {error}")

        def one_task(i):
            family = FAMILIES[i % len(FAMILIES)]
            try:
                status, message = run_task(stubs, orchestrator, family, 1000 + i // len(FAMILIES),
                                           args.task_deadline_s)
                if status not in ("TASK_STATUS_SUCCEEDED", "TASK_STATUS_PARTIAL"):
                    record_error(f"task {i} ({family}) {status}", message)
            except grpc.RpcError as error:
                status = f"RPC_{error.code().name}"
                record_error(f"task {i} ({family})", error.details())
            with lock:
                result["task_outcomes"][status] = result["task_outcomes"].get(status, 0) + 1
                result["tasks"] += 1

        def one_cycle(i):
            try:
                world_cycle(stubs, arm, FAMILIES[i % len(FAMILIES)], 2000 + i, 60.0)
            except grpc.RpcError as error:
                record_error(f"world cycle {i}", error.details())
            with lock:
                result["world_cycles"] += 1

        sample()
        cycles_per_task = args.world_cycles / args.tasks if args.tasks else 0.0
        next_cycle = 0
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.concurrency) as pool:
            for batch_start in range(0, max(args.tasks, 1 if args.world_cycles else 0), args.sample_every):
                if time.monotonic() - started > args.time_limit_s:
                    result["stopped"] = f"time limit {args.time_limit_s} s reached"
                    break
                batch = range(batch_start, min(batch_start + args.sample_every, args.tasks))
                want_cycles = args.world_cycles if batch_start + args.sample_every >= args.tasks else \
                    int(round((batch_start + args.sample_every) * cycles_per_task))
                futures = [pool.submit(one_task, i) for i in batch]
                futures += [pool.submit(one_cycle, c) for c in range(next_cycle, min(want_cycles, args.world_cycles))]
                next_cycle = max(next_cycle, min(want_cycles, args.world_cycles))
                for future in futures:
                    future.result()  # A bug in this script surfaces here, not as a silent zero.
                sample()
    finally:
        result["wall_s"] = round(time.monotonic() - started, 1)
        result["machine"]["load_average_end"] = os.getloadavg()
        subprocess.run([stack, "stop", run_dir], check=False)
    result["growth"] = growth(result["samples"], args.warmup_fraction)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(result, f, indent=2)
    print(json.dumps({"tasks": result["tasks"], "world_cycles": result["world_cycles"],
                      "task_outcomes": result["task_outcomes"], "wall_s": result["wall_s"],
                      "growth": result["growth"]}, indent=2))
    if args.require_all_succeeded:
        unread = [n for smp in result["samples"] for n, v in smp["rss_mb"].items() if v is None]
        if (result["task_outcomes"].get("TASK_STATUS_SUCCEEDED", 0) != args.tasks or result["errors"] or unread
                or result["world_cycles"] != args.world_cycles):
            print(f"soak: not every task succeeded or an RSS was unread: {result['task_outcomes']} "
                  f"{result['errors'][:3]} unread={sorted(set(unread))}", file=sys.stderr)
            return 1
    if args.max_growth_mb is not None:
        over = {n: g["growth_after_warmup_mb"] for n, g in result["growth"].items()
                if g["growth_after_warmup_mb"] > args.max_growth_mb}
        if over:
            print(f"soak: grew more than {args.max_growth_mb} MB after warm-up: {over}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
