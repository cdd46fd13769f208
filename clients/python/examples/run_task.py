#!/usr/bin/python3
"""Runs one task on an ExS2D orchestrator and prints its events as they arrive.

    tools/stack.sh start build /tmp/exs2d-run && set -a && . /tmp/exs2d-run/addresses.env && set +a
    PYTHONPATH=clients/python /usr/bin/python3 clients/python/examples/run_task.py \
        --family blocks-in-bowls --seed 7
    PYTHONPATH=clients/python /usr/bin/python3 clients/python/examples/run_task.py \
        --instruction "put the red block in the red bowl" --sequential

Exit status: 0 when the task SUCCEEDED, 1 when it ended otherwise, 2 on an RPC error.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import grpc  # noqa: E402

from exs2d_client import Client, describe  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--address", default=os.environ.get("EXS2D_ADDRESS", "127.0.0.1:50050"),
                        help="orchestrator host:port (default $EXS2D_ADDRESS)")
    parser.add_argument("--instruction", default="", help="instruction (default: the episode's own)")
    parser.add_argument("--family", default="blocks-in-bowls", help="simulated task family")
    parser.add_argument("--seed", type=int, default=1, help="episode seed")
    parser.add_argument("--split", default="train", choices=["train", "eval"], help="color/shape split")
    parser.add_argument("--no-episode", action="store_true", help="run on the cell as it is (hardware)")
    parser.add_argument("--sequential", action="store_true", help="single-arm baseline")
    parser.add_argument("--max-rounds", type=int, default=0)
    parser.add_argument("--timeout-s", type=float, default=600.0)
    parser.add_argument("--token-file", help="bearer token file")
    parser.add_argument("--tls-ca", help="CA bundle: turns TLS on")
    parser.add_argument("--tls-cert", help="client certificate (mutual TLS)")
    parser.add_argument("--tls-key", help="client key (mutual TLS)")
    args = parser.parse_args()

    options = {"max_rounds": args.max_rounds}
    if args.sequential:
        options["mode"] = "EXECUTION_MODE_SEQUENTIAL"
    episode = None if args.no_episode else {"family": args.family, "seed": str(args.seed),
                                             "split": "TASK_SPLIT_" + args.split.upper()}
    try:
        with Client(args.address, token_file=args.token_file, ca_file=args.tls_ca, cert_file=args.tls_cert,
                    key_file=args.tls_key) as client:
            final = None
            for event in client.execute(args.instruction, sim_episode=episode, options=options,
                                        timeout_s=args.timeout_s):
                print(describe(event), flush=True)
                if event.WhichOneof("event") == "finished":
                    final = event.finished
    except grpc.RpcError as e:
        print(f"error: {e.code().name}: {e.details()}", file=sys.stderr)
        return 2
    return 0 if final is not None and final.status == client.pb.TASK_STATUS_SUCCEEDED else 1


if __name__ == "__main__":
    sys.exit(main())
