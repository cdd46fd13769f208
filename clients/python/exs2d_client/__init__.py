"""ExS2D Python client: the orchestrator's public API (ExecuteTask, WatchTask, GetTask, ListTasks,
CancelTask) with resumable event streams, retries, bearer tokens and TLS. See client.py."""
from exs2d_client._stubs import load as load_stubs
from exs2d_client.client import Client, describe, service_config

__all__ = ["Client", "describe", "load_stubs", "service_config"]
