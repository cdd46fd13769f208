"""The ExS2D public API (exs2d.orchestrator.v1.OrchestratorService) from Python.

    from exs2d_client import Client

    with Client("127.0.0.1:50050", token="...") as client:
        for event in client.execute(sim_episode={"family": "blocks-in-bowls", "seed": 7}):
            print(exs2d_client.describe(event))
        task = client.get(task_id)

Behaviour:
  - execute() and watch() stream TaskEvents (task_id + sequence) and end with the TaskFinished event (the
    stream's closing status is not surfaced once that event has arrived).
  - execute() streams TaskEvents (task_id + sequence). Every call carries a client_request_id (a fresh UUID
    unless given), so the server never starts the same task twice; when the stream breaks with UNAVAILABLE
    after the task was accepted, execute() resumes it with WatchTask(task_id, after_sequence=<last seen>),
    so the caller sees every event exactly once, in order.
  - Unary reads (GetTask, ListTasks) and CancelTask are retried by the channel on UNAVAILABLE (gRPC service
    config retryPolicy, exponential backoff); so is ExecuteTask, which the client_request_id makes safe.
  - Bearer token (`authorization: Bearer <token>`) on every call when token or token_file is given; TLS with
    a CA file (and a client certificate for mutual TLS) when tls=True.
  - Errors are grpc.RpcError with the server's code and message (INVALID_ARGUMENT names the field,
    NOT_FOUND for an unknown task, FAILED_PRECONDITION for a busy hardware cell, UNAUTHENTICATED...).

Thread-safety: a Client may be shared by threads (gRPC channels and stubs are thread-safe).
"""
import json
import time
import uuid

import grpc
from google.protobuf import json_format

from exs2d_client import _stubs

SERVICE = "exs2d.orchestrator.v1.OrchestratorService"
# Methods the channel may retry on UNAVAILABLE (ExecuteTask is safe thanks to client_request_id).
RETRIED_METHODS = ("ExecuteTask", "WatchTask", "GetTask", "ListTasks", "CancelTask")


def service_config(max_attempts=4, initial_backoff_s=0.1, max_backoff_s=2.0):
    return {
        "loadBalancingConfig": [{"round_robin": {}}],
        "methodConfig": [{
            "name": [{"service": SERVICE, "method": m} for m in RETRIED_METHODS],
            "retryPolicy": {
                "maxAttempts": max_attempts,
                "initialBackoff": f"{initial_backoff_s}s",
                "maxBackoff": f"{max_backoff_s}s",
                "backoffMultiplier": 2,
                "retryableStatusCodes": ["UNAVAILABLE"],
            },
        }],
    }


def _read_token(path):
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line and not line.startswith("#"):
                return line
    raise ValueError(f"token_file {path!r} holds no token")


def _read(path):
    with open(path, "rb") as f:
        return f.read()


class Client:
    """A connection to one orchestrator. See the module docstring."""

    def __init__(self, address, *, token=None, token_file=None, tls=False, ca_file=None, cert_file=None,
                 key_file=None, server_name=None, timeout_s=30.0, resume_attempts=5):
        if not address:
            raise ValueError("address is required (host:port)")
        if token and token_file:
            raise ValueError("give token or token_file, not both")
        if bool(cert_file) != bool(key_file):
            raise ValueError("cert_file and key_file go together")
        self.pb = _stubs.load().orchestrator_pb2
        self._modules = _stubs.load()
        self._token = _read_token(token_file) if token_file else token
        self._timeout_s = timeout_s
        self._resume_attempts = resume_attempts
        options = [("grpc.service_config", json.dumps(service_config())), ("grpc.enable_retries", 1),
                   ("grpc.max_receive_message_length", 64 * 1024 * 1024)]
        if server_name:
            options.append(("grpc.ssl_target_name_override", server_name))
        if tls or ca_file or cert_file:
            credentials = grpc.ssl_channel_credentials(
                root_certificates=_read(ca_file) if ca_file else None,
                private_key=_read(key_file) if key_file else None,
                certificate_chain=_read(cert_file) if cert_file else None)
            self._channel = grpc.secure_channel(address, credentials, options=options)
        else:
            self._channel = grpc.insecure_channel(address, options=options)
        self._stub = self._modules.orchestrator_pb2_grpc.OrchestratorServiceStub(self._channel)

    # ---------------------------------------------------------------- lifecycle

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def wait_ready(self, timeout_s=10.0):
        """Blocks until the channel is connected; grpc.FutureTimeoutError otherwise."""
        grpc.channel_ready_future(self._channel).result(timeout=timeout_s)

    # ---------------------------------------------------------------- calls

    def _metadata(self):
        return (("authorization", f"Bearer {self._token}"),) if self._token else ()

    def _timeout(self, timeout_s):
        return self._timeout_s if timeout_s is None else timeout_s

    def execute(self, instruction="", *, sim_episode=None, options=None, cell_id="", client_request_id=None,
                timeout_s=None, resume=True):
        """Runs a task; yields its TaskEvents until it finishes.

        sim_episode: SimEpisode or dict {"family", "seed", "split"}; options: TaskOptions or dict with the
        proto's field names (enums by name, e.g. {"mode": "EXECUTION_MODE_SEQUENTIAL", "max_rounds": 10}).
        timeout_s bounds the whole stream (default: no bound beyond the server's task deadline).
        """
        request = self.pb.ExecuteTaskRequest(instruction=instruction, cell_id=cell_id,
                                             client_request_id=client_request_id or str(uuid.uuid4()))
        if sim_episode is not None:
            request.sim_episode.CopyFrom(self._message(sim_episode, self.pb.SimEpisode))
        if options is not None:
            request.options.CopyFrom(self._message(options, self.pb.TaskOptions))
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        task_id, last_sequence = None, 0
        try:
            call = self._stub.ExecuteTask(request, metadata=self._metadata(), timeout=timeout_s)
            for response in call:
                task_id, last_sequence = response.event.task_id, response.event.sequence
                yield response.event
                if response.event.WhichOneof("event") == "finished":
                    # The finished event is the end of the task, whatever status the stream closes with.
                    call.cancel()
                    return
            return
        except grpc.RpcError as e:
            if not resume or task_id is None or e.code() != grpc.StatusCode.UNAVAILABLE:
                raise
        yield from self._resume(task_id, last_sequence, deadline)

    def _resume(self, task_id, last_sequence, deadline):
        attempt = 0
        while True:
            remaining = None if deadline is None else max(0.0, deadline - time.monotonic())
            try:
                for event in self.watch(task_id, after_sequence=last_sequence, timeout_s=remaining):
                    last_sequence = event.sequence
                    yield event
                return
            except grpc.RpcError as e:
                attempt += 1
                if e.code() != grpc.StatusCode.UNAVAILABLE or attempt >= self._resume_attempts:
                    raise
                time.sleep(min(2.0, 0.1 * 2 ** attempt))

    def watch(self, task_id, after_sequence=0, timeout_s=None):
        """Yields a task's events with sequence > after_sequence, then live ones until it finishes."""
        request = self.pb.WatchTaskRequest(task_id=task_id, after_sequence=after_sequence)
        call = self._stub.WatchTask(request, metadata=self._metadata(), timeout=timeout_s)
        for response in call:
            yield response.event
            if response.event.WhichOneof("event") == "finished":
                call.cancel()
                return

    def get(self, task_id, timeout_s=None):
        """The stored Task."""
        return self._stub.GetTask(self.pb.GetTaskRequest(task_id=task_id), metadata=self._metadata(),
                                  timeout=self._timeout(timeout_s)).task

    def list(self, page_size=0, page_token="", status=None, timeout_s=None):
        """One page of tasks, newest first: (tasks, next_page_token). status: TaskStatus value or name."""
        request = self.pb.ListTasksRequest(page_size=page_size, page_token=page_token)
        if status is not None:
            request.status_filter = self.pb.TaskStatus.Value(status) if isinstance(status, str) else status
        response = self._stub.ListTasks(request, metadata=self._metadata(), timeout=self._timeout(timeout_s))
        return list(response.tasks), response.next_page_token

    def list_all(self, status=None, page_size=100):
        """Every task, newest first, following the page tokens."""
        token = ""
        while True:
            tasks, token = self.list(page_size=page_size, page_token=token, status=status)
            yield from tasks
            if not token:
                return

    def cancel(self, task_id, reason="", timeout_s=None):
        """Cancels a running task; returns the Task after cancelling."""
        return self._stub.CancelTask(self.pb.CancelTaskRequest(task_id=task_id, reason=reason),
                                     metadata=self._metadata(), timeout=self._timeout(timeout_s)).task

    @staticmethod
    def _message(value, cls):
        if isinstance(value, cls):
            return value
        if isinstance(value, dict):
            return json_format.ParseDict(value, cls(), ignore_unknown_fields=False)
        raise TypeError(f"expected {cls.__name__} or dict, got {type(value).__name__}")


def describe(event):
    """One human-readable line for a TaskEvent."""
    pb = _stubs.load().orchestrator_pb2
    kind = event.WhichOneof("event") or "unknown"
    body = getattr(event, kind) if kind != "unknown" else None
    detail = ""
    if kind == "accepted":
        detail = f"instruction={body.instruction!r} world={body.world_id or '-'}"
    elif kind == "observation_captured":
        detail = f"round={body.round} {body.width}x{body.height}"
    elif kind == "scene_described":
        detail = f"{body.object_count} objects: {body.text[:80]!r}"
    elif kind == "subtasks_generated":
        detail = (f"{len(body.dag.subtasks)} subtasks by {body.backend}, lower bound "
                  f"{body.rounds_lower_bound} rounds{' (replanned)' if body.replanned else ''}")
    elif kind == "round_planned":
        detail = (f"round {body.round}: {len(body.assignments)} assignment(s), {body.duration_s:.2f}s"
                  f"{' single-arm fallback: ' + body.fallback_reason if body.single_arm_fallback else ''}")
    elif kind == "round_executed":
        arms = ", ".join(f"{a.arm}:{a.subtask_id or 'idle'}" for a in body.arms)
        detail = f"round {body.round}: {arms} ({body.motion_time_s:.2f}s)"
    elif kind == "subtask_done":
        detail = f"{body.subtask_id} by {body.arm} in round {body.round}"
    elif kind == "subtask_retried":
        detail = f"{body.subtask_id} attempt {body.attempt}: {body.reason}"
    elif kind in ("subtask_failed",):
        detail = f"{body.subtask_id}: {body.reason}"
    elif kind == "arm_dropped":
        detail = f"{body.arm}: {body.reason}"
    elif kind == "finished":
        m = body.metrics
        detail = (f"{pb.TaskStatus.Name(body.status)} rounds={m.rounds} (lower bound {m.rounds_lower_bound}) "
                  f"done={m.subtasks_done}/{m.subtasks_total} reward={m.reward:.2f} "
                  f"{body.status_message}").strip()
    return f"[{event.task_id} #{event.sequence}] {kind} {detail}".rstrip()
