"""Python stubs for the ExS2D protos, generated from proto/ with grpc_tools.protoc on first use.

The generated modules mirror the proto packages (exs2d.orchestrator.v1.orchestrator_pb2, ...). They are
written once per distinct proto tree into a cache directory named by a hash of the .proto files, so an edit
to proto/ regenerates them and concurrent processes never see half-written files (atomic rename).

Where the protos are: $EXS2D_PROTO_DIR, else the repository's proto/ next to this package
(clients/python/../../proto). Where the stubs go: $EXS2D_CLIENT_STUB_DIR, else
$XDG_CACHE_HOME/exs2d_client (default ~/.cache/exs2d_client), else a temporary directory.
"""
import hashlib
import importlib
import os
import shutil
import sys
import tempfile
import threading

_lock = threading.Lock()
_loaded = None


def proto_dir():
    explicit = os.environ.get("EXS2D_PROTO_DIR")
    if explicit:
        return explicit
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, "..", "..", "..", "proto"))


def _proto_files(root):
    files = []
    for directory, _, names in os.walk(os.path.join(root, "exs2d")):
        files += [os.path.join(directory, n) for n in names if n.endswith(".proto")]
    return sorted(files)


def _digest(root, files):
    h = hashlib.sha256()
    for path in files:
        h.update(os.path.relpath(path, root).encode())
        with open(path, "rb") as f:
            h.update(f.read())
    return h.hexdigest()[:16]


def _cache_root():
    explicit = os.environ.get("EXS2D_CLIENT_STUB_DIR")
    if explicit:
        return explicit
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(cache, "exs2d_client")


def _generate(root, files, out_dir):
    from grpc_tools import protoc  # Debian: python3-grpc-tools

    well_known = os.path.join(os.path.dirname(protoc.__file__), "_proto")
    args = ["grpc_tools.protoc", f"-I{root}", f"-I{well_known}", f"--python_out={out_dir}",
            f"--grpc_python_out={out_dir}"] + files
    if protoc.main(args) != 0:
        raise RuntimeError(f"grpc_tools.protoc failed on {root}")
    # Namespace-free imports need an __init__.py in every generated package directory.
    for directory, _, _ in os.walk(out_dir):
        init = os.path.join(directory, "__init__.py")
        if not os.path.exists(init):
            open(init, "w").close()


def load():
    """Generates (if needed) and imports the stubs; returns a namespace with the modules used here."""
    global _loaded
    with _lock:
        if _loaded is not None:
            return _loaded
        root = proto_dir()
        files = _proto_files(root)
        if not files:
            raise RuntimeError(f"no .proto files under {root}/exs2d (set EXS2D_PROTO_DIR)")
        digest = _digest(root, files)
        try:
            cache = _cache_root()
            os.makedirs(cache, exist_ok=True)
        except OSError:
            cache = tempfile.mkdtemp(prefix="exs2d_client_")
        target = os.path.join(cache, digest)
        if not os.path.isdir(target):
            staging = tempfile.mkdtemp(prefix=f".{digest}.", dir=cache)
            _generate(root, files, staging)
            try:
                os.rename(staging, target)
            except OSError:
                shutil.rmtree(staging, ignore_errors=True)  # another process won the race
        if target not in sys.path:
            sys.path.insert(0, target)

        class Modules:
            orchestrator_pb2 = importlib.import_module("exs2d.orchestrator.v1.orchestrator_pb2")
            orchestrator_pb2_grpc = importlib.import_module("exs2d.orchestrator.v1.orchestrator_pb2_grpc")
            arm_pb2 = importlib.import_module("exs2d.arm.v1.arm_gateway_pb2")
            arm_pb2_grpc = importlib.import_module("exs2d.arm.v1.arm_gateway_pb2_grpc")
            grounding_pb2 = importlib.import_module("exs2d.grounding.v1.grounding_pb2")
            grounding_pb2_grpc = importlib.import_module("exs2d.grounding.v1.grounding_pb2_grpc")
            coordination_pb2 = importlib.import_module("exs2d.coordination.v1.coordination_pb2")
            image_pb2 = importlib.import_module("exs2d.common.v1.image_pb2")

        _loaded = Modules
        return _loaded
