#!/usr/bin/python3
"""Grounding scale-out on loopback (docs/architecture.md §8, issue 9 item 4).

Starts 1, 2 and 4 (--counts) exs2d_grounding processes on 127.0.0.1 behind one round-robin target
(ipv4:127.0.0.1:p1,127.0.0.1:p2,...), runs a fixed number of GroundSubtask calls with a bounded number in
flight, and reports throughput and latency percentiles per process count. Then, with --kill-one, it runs the
same load on --kill-replicas processes and SIGKILLs one of them once a third of the calls are done: every
call must still succeed, because the channel retries UNAVAILABLE for this idempotent method (gRPC service
config retryPolicy, as common/client ChannelFactory sets it for the orchestrator).

The request is real: a simulated arm gateway (exs2d_arm_gateway, backend sim) is reset to an episode
(--family, --seed), its camera Capture is the observation, its cell model gives the workspace, and the
episode's first ground-truth subtask is the subtask.

    tools/scaleout_bench/scaleout_bench.py --build-dir build --out results/grounding_scaleout.json
    tools/scaleout_bench/scaleout_bench.py --build-dir build --counts 2 --calls 60 --kill-one --check

Output JSON: {"machine": {...}, "request_bytes", "runs": [{"processes", "calls", "concurrency", "ok",
"failed", "wall_s", "throughput_per_s", "latency_ms": {"p50", "p90", "p99", "max"}, "per_process_calls"?}],
"kill_one": {..., "killed_after_calls", "failed", "errors"}}. --check exits 1 when the kill-one run had a
failed call. Every phase is bounded (--time-limit-s per run, start-up timeouts); servers bind 127.0.0.1 only.
"""
import argparse
import concurrent.futures
import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients", "python"))

import grpc  # noqa: E402

from exs2d_client import load_stubs  # noqa: E402

GROUNDING_SERVICE = "exs2d.grounding.v1.GroundingService"
SOURCE = os.environ.get("EXS2D_SOURCE_DIR") or os.path.abspath(
    os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


class Server:
    """One service process on a free loopback port (read from its EXS2D_LISTENING line)."""

    def __init__(self, build_dir, service, log_dir, name, env=None, timeout_s=60):
        self.name = name
        self.log_path = os.path.join(log_dir, name + ".log")
        full_env = dict(os.environ)
        upper = service.upper()
        full_env[f"EXS2D_{upper}_SERVER_HOST"] = "127.0.0.1"
        full_env.update(env or {})
        args = [os.path.join(build_dir, "bin", f"exs2d_{service}"), "--port", "0"]
        config = os.path.join(SOURCE, "services", service, "config.yaml")
        if os.path.exists(config):
            args += ["--config", config]
        self.log = open(self.log_path, "w")
        self.process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=self.log, stdin=subprocess.DEVNULL,
                                        env=full_env, cwd=SOURCE, text=True)
        self.address = None
        found = threading.Event()

        def read():
            for line in self.process.stdout:
                if self.address is None and line.startswith("EXS2D_LISTENING "):
                    self.address = "127.0.0.1:" + line.strip().rsplit(":", 1)[1]
                    found.set()
                self.log.write(line)
            found.set()

        threading.Thread(target=read, daemon=True).start()
        if not found.wait(timeout_s) or self.address is None:
            self.kill()
            raise RuntimeError(f"{name} did not start; see {self.log_path}")
        wait_serving(build_dir, self.address, timeout_s, self.log_path)

    def terminate(self, timeout_s=15):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.kill()

    def kill(self):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=10)


def wait_serving(build_dir, address, timeout_s, log_path):
    probe = os.path.join(build_dir, "bin", "exs2d_health_probe")
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if subprocess.run([probe, f"--addr={address}", "--timeout_s=2"], capture_output=True).returncode == 0:
            return
        time.sleep(0.1)
    raise RuntimeError(f"{address} never became SERVING; see {log_path}")


def build_request(stubs, build_dir, log_dir, family, seed):
    """A GroundSubtaskRequest from a simulated cell: Capture + cell workspace + first ground-truth subtask."""
    gateway = Server(build_dir, "arm_gateway", log_dir, "arm_gateway",
                     env={"EXS2D_ARM_GATEWAY_BACKEND": "sim",
                          "EXS2D_ARM_GATEWAY_CELL": os.path.join(SOURCE, "deploy/cells/sim_default.yaml")})
    try:
        channel = grpc.insecure_channel(gateway.address)
        arm = stubs.arm_pb2_grpc.ArmGatewayServiceStub(channel)
        reset = arm.ResetWorld(stubs.arm_pb2.ResetWorldRequest(
            family=family, seed=seed, split=stubs.arm_pb2.TASK_SPLIT_TRAIN), timeout=120)
        capture = arm.Capture(stubs.arm_pb2.CaptureRequest(), timeout=60)
        cell = arm.GetCellModel(stubs.arm_pb2.GetCellModelRequest(), timeout=30)
        channel.close()
    finally:
        gateway.terminate()
    if not reset.ground_truth.subtasks:
        raise RuntimeError(f"episode {family}/{seed} has no subtasks")
    request = stubs.grounding_pb2.GroundSubtaskRequest(instruction=reset.instruction)
    request.observation.CopyFrom(capture.observation)
    request.workspace.CopyFrom(cell.workspace)
    request.subtask.CopyFrom(reset.ground_truth.subtasks[0])
    return request


def grounding_channel(addresses, max_attempts=5, retry_buffer_bytes=32 << 20):
    config = {
        "loadBalancingConfig": [{"round_robin": {}}],
        "methodConfig": [{
            "name": [{"service": GROUNDING_SERVICE}],
            "retryPolicy": {"maxAttempts": max_attempts, "initialBackoff": "0.05s", "maxBackoff": "1s",
                            "backoffMultiplier": 2, "retryableStatusCodes": ["UNAVAILABLE"]},
        }],
    }
    # gRPC stops retrying a call ("commits" it) once its sent messages exceed the per-call retry buffer,
    # 256 KiB by default: a ~1 MB observation would never be retried. Keep it above the request size.
    options = [("grpc.service_config", json.dumps(config)), ("grpc.enable_retries", 1),
               ("grpc.per_rpc_retry_buffer_size", retry_buffer_bytes),
               ("grpc.max_send_message_length", 64 << 20), ("grpc.max_receive_message_length", 64 << 20)]
    return grpc.insecure_channel("ipv4:" + ",".join(addresses), options=options)


def percentile(sorted_values, q):
    if not sorted_values:
        return None
    index = min(len(sorted_values) - 1, max(0, int(round(q * (len(sorted_values) - 1)))))
    return sorted_values[index]


def run_load(stubs, request, addresses, calls, concurrency, time_limit_s, call_timeout_s, on_progress=None,
             retry_buffer_bytes=32 << 20):
    """Fixed number of calls, at most `concurrency` in flight, stopped at time_limit_s (unstarted calls are
    then counted as not run)."""
    channel = grounding_channel(addresses, retry_buffer_bytes=retry_buffer_bytes)
    stub = stubs.grounding_pb2_grpc.GroundingServiceStub(channel)
    grpc.channel_ready_future(channel).result(timeout=30)
    # Warm-up: one call per process so connection set-up is not measured.
    for _ in addresses:
        stub.GroundSubtask(request, timeout=call_timeout_s)
    latencies, errors = [], []
    lock = threading.Lock()
    done = [0]
    started = time.monotonic()
    deadline = started + time_limit_s

    def one(_):
        if time.monotonic() > deadline:
            return "skipped"
        t0 = time.monotonic()
        try:
            stub.GroundSubtask(request, timeout=call_timeout_s)
            result = ("ok", time.monotonic() - t0)
        except grpc.RpcError as e:
            result = ("error", f"{e.code().name}: {e.details()}")
        with lock:
            done[0] += 1
            if result[0] == "ok":
                latencies.append(result[1])
            else:
                errors.append(result[1])
            count = done[0]
        if on_progress:
            on_progress(count)
        return result[0]

    with concurrent.futures.ThreadPoolExecutor(max_workers=concurrency) as pool:
        outcomes = list(pool.map(one, range(calls)))
    wall = time.monotonic() - started
    channel.close()
    latencies.sort()
    ms = lambda v: None if v is None else round(v * 1000.0, 2)  # noqa: E731
    return {
        "processes": len(addresses),
        "calls": calls,
        "concurrency": concurrency,
        "ok": outcomes.count("ok"),
        "failed": outcomes.count("error"),
        "not_run_time_limit": outcomes.count("skipped"),
        "wall_s": round(wall, 3),
        "throughput_per_s": round(outcomes.count("ok") / wall, 2) if wall > 0 else None,
        "latency_ms": {"p50": ms(percentile(latencies, 0.50)), "p90": ms(percentile(latencies, 0.90)),
                       "p99": ms(percentile(latencies, 0.99)), "max": ms(latencies[-1] if latencies else None)},
        "errors": sorted(set(errors))[:10],
    }


def start_grounding(build_dir, log_dir, count, tag):
    servers = []
    try:
        for i in range(count):
            servers.append(Server(build_dir, "grounding", log_dir, f"grounding_{tag}_{i + 1}"))
    except Exception:
        for s in servers:
            s.kill()
        raise
    return servers


def main():
    parser = argparse.ArgumentParser(description="grounding scale-out bench on loopback")
    parser.add_argument("--build-dir", default=os.environ.get("EXS2D_BINARY_DIR", os.path.join(SOURCE, "build")))
    parser.add_argument("--counts", default="1,2,4", help="grounding process counts")
    parser.add_argument("--calls", type=int, default=200, help="calls per run")
    parser.add_argument("--concurrency", type=int, default=8, help="calls in flight")
    parser.add_argument("--time-limit-s", type=float, default=120.0, help="bound per run")
    parser.add_argument("--call-timeout-s", type=float, default=30.0)
    parser.add_argument("--family", default="blocks-in-bowls")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--kill-one", action="store_true", help="also run the kill-one-replica scenario")
    parser.add_argument("--kill-replicas", type=int, default=2)
    parser.add_argument("--kill-signal", choices=["KILL", "TERM"], default="KILL")
    parser.add_argument("--check", action="store_true", help="exit 1 if a kill-one call failed")
    parser.add_argument("--retry-buffer-bytes", type=int, default=32 << 20,
                        help="grpc.per_rpc_retry_buffer_size (gRPC default 262144 disables retries of big calls)")
    parser.add_argument("--out", help="JSON output file (default: stdout only)")
    parser.add_argument("--keep-logs", action="store_true", help="keep the servers' logs (kept on failure)")
    args = parser.parse_args()

    stubs = load_stubs()
    log_dir = tempfile.mkdtemp(prefix="exs2d-scaleout-")
    request = build_request(stubs, args.build_dir, log_dir, args.family, args.seed)
    result = {
        "bench": "grounding_scaleout",
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform()},
        "episode": {"family": args.family, "seed": args.seed},
        "request_bytes": request.ByteSize(),
        "logs": log_dir,
        "runs": [],
    }
    counts = [int(c) for c in args.counts.split(",") if c.strip()] if args.counts else []
    for count in counts:
        servers = start_grounding(args.build_dir, log_dir, count, f"n{count}")
        try:
            run = run_load(stubs, request, [s.address for s in servers], args.calls, args.concurrency,
                           args.time_limit_s, args.call_timeout_s, retry_buffer_bytes=args.retry_buffer_bytes)
        finally:
            for s in servers:
                s.terminate()
        print(f"[scaleout] {count} process(es): {run['throughput_per_s']} calls/s, p50 {run['latency_ms']['p50']} "
              f"ms, p99 {run['latency_ms']['p99']} ms, failed {run['failed']}", file=sys.stderr)
        result["runs"].append(run)
    if result["runs"]:
        base = result["runs"][0]["throughput_per_s"] or 0
        for run in result["runs"]:
            run["speedup_vs_first"] = round(run["throughput_per_s"] / base, 2) if base else None

    if args.kill_one:
        servers = start_grounding(args.build_dir, log_dir, args.kill_replicas, "kill")
        victim = servers[-1]
        kill_at = max(1, args.calls // 3)
        killed = {"after": None}

        def progress(count):
            if count >= kill_at and killed["after"] is None:
                killed["after"] = count
                victim.process.send_signal(signal.SIGKILL if args.kill_signal == "KILL" else signal.SIGTERM)

        try:
            run = run_load(stubs, request, [s.address for s in servers], args.calls, args.concurrency,
                           args.time_limit_s, args.call_timeout_s, on_progress=progress,
                           retry_buffer_bytes=args.retry_buffer_bytes)
        finally:
            for s in servers:
                s.terminate()
        run["killed_signal"] = "SIG" + args.kill_signal
        run["retry_buffer_bytes"] = args.retry_buffer_bytes
        run["killed_after_calls"] = killed["after"]
        run["victim_exited"] = victim.process.poll() is not None
        result["kill_one"] = run
        print(f"[scaleout] kill-one ({args.kill_replicas} processes, SIG{args.kill_signal} after "
              f"{killed['after']} calls): ok {run['ok']}, failed {run['failed']}, not run {run['not_run_time_limit']}"
              f"{' errors: ' + '; '.join(run['errors']) if run['errors'] else ''}", file=sys.stderr)

    text = json.dumps(result, indent=2)
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as f:
            f.write(text + "\n")
    print(text)
    if args.check and args.kill_one:
        run = result["kill_one"]
        if run["failed"] or run["ok"] != args.calls or run["killed_after_calls"] is None:
            print(f"[scaleout] FAIL: calls failed (or did not all run) while one replica was killed; logs in "
                  f"{log_dir}", file=sys.stderr)
            return 1
    if not args.keep_logs:
        shutil.rmtree(log_dir, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
