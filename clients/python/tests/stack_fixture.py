"""Starts the five services with tools/stack.sh for a test class and stops them afterwards.

Environment: EXS2D_SOURCE_DIR (repository, default: found from this file), EXS2D_BINARY_DIR (build tree,
default <repo>/build). The stack's orchestrator requires a bearer token (written to the run directory), so
the tests exercise token auth as well.
"""
import os
import subprocess
import tempfile

SOURCE = os.environ.get("EXS2D_SOURCE_DIR") or os.path.abspath(
    os.path.join(os.path.dirname(__file__), "..", "..", ".."))
BINARY = os.environ.get("EXS2D_BINARY_DIR") or os.path.join(SOURCE, "build")
STACK = os.path.join(SOURCE, "tools", "stack.sh")
TOKEN = "exs2d-python-client-test-token"


class Stack:
    def __init__(self, grounding_replicas=2):
        self.run_dir = tempfile.mkdtemp(prefix="exs2d-py-client-")
        self.token_file = os.path.join(self.run_dir, "tokens")
        with open(self.token_file, "w") as f:
            f.write("# test tokens\n" + TOKEN + "\n")
        env = dict(os.environ)
        env["EXS2D_ORCHESTRATOR_SERVER_AUTH_TOKEN_FILE"] = self.token_file
        result = subprocess.run(
            [STACK, "start", BINARY, self.run_dir, "--grounding-replicas", str(grounding_replicas),
             "--timeout", "90"],
            env=env, capture_output=True, text=True, timeout=150)
        if result.returncode != 0:
            raise RuntimeError(f"tools/stack.sh start failed:\n{result.stderr}")
        self.addresses = {}
        with open(os.path.join(self.run_dir, "addresses.env")) as f:
            for line in f:
                if "=" in line and not line.startswith("#"):
                    key, value = line.strip().split("=", 1)
                    self.addresses[key] = value
        self.address = self.addresses["EXS2D_ADDRESS"]

    def stop(self):
        subprocess.run([STACK, "stop", self.run_dir], capture_output=True, text=True, timeout=60)
