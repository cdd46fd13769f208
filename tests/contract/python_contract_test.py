#!/usr/bin/python3
"""Proves the contracts work from another language: Python stubs are generated from proto/ at test time
(Debian's python3-grpc-tools), each service binary is started on a free loopback port, and the test checks
health and calls one RPC of each service.

Run by ctest; by hand: EXS2D_SOURCE_DIR=. EXS2D_BINARY_DIR=build /usr/bin/python3 tests/contract/python_contract_test.py
"""
import importlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

SOURCE = os.environ.get("EXS2D_SOURCE_DIR", ".")
BINARY = os.environ.get("EXS2D_BINARY_DIR", "build")
GRPC_PROTO = "/usr/share/grpc-proto"


def generate_stubs(out_dir):
    from grpc_tools import protoc
    well_known = os.path.join(os.path.dirname(protoc.__file__), "_proto")
    protos = []
    for root, _, files in os.walk(os.path.join(SOURCE, "proto", "exs2d")):
        protos += [os.path.join(root, f) for f in files if f.endswith(".proto")]
    # The health contract keeps its package (grpc.health.v1) but is generated under another module path: a
    # top-level "grpc" package of generated code would shadow the grpcio library.
    health_root = os.path.join(out_dir, "_health_src")
    os.makedirs(os.path.join(health_root, "exs2d_health"), exist_ok=True)
    shutil.copy(os.path.join(GRPC_PROTO, "grpc/health/v1/health.proto"),
                os.path.join(health_root, "exs2d_health", "health.proto"))
    protos.append(os.path.join(health_root, "exs2d_health", "health.proto"))
    args = ["protoc", f"-I{os.path.join(SOURCE, 'proto')}", f"-I{health_root}", f"-I{well_known}",
            f"--python_out={out_dir}", f"--grpc_python_out={out_dir}"] + protos
    if protoc.main(args) != 0:
        raise RuntimeError("protoc failed")
    sys.path.insert(0, out_dir)


class Server:
    """A service binary on a free port; the port comes from its EXS2D_LISTENING line."""

    def __init__(self, binary, config, env=None):
        full_env = dict(os.environ)
        full_env.update(env or {})
        self.log = tempfile.NamedTemporaryFile(prefix="exs2d-py-", suffix=".log", delete=False)
        self.process = subprocess.Popen(
            [os.path.join(BINARY, "bin", binary), "--port", "0", "--config", os.path.join(SOURCE, config)],
            stdout=subprocess.PIPE, stderr=self.log, env=full_env, text=True)
        for line in self.process.stdout:
            if line.startswith("EXS2D_LISTENING "):
                self.address = "127.0.0.1:" + line.strip().rsplit(":", 1)[1]
                break
        else:
            raise RuntimeError(f"{binary} exited before listening; see {self.log.name}")

    def stop(self):
        self.process.terminate()
        self.process.wait(timeout=15)


class PythonContractTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stub_dir = tempfile.mkdtemp(prefix="exs2d-stubs-")
        generate_stubs(cls.stub_dir)
        import grpc
        cls.grpc = grpc
        cls.health = importlib.import_module("exs2d_health.health_pb2")
        cls.health_grpc = importlib.import_module("exs2d_health.health_pb2_grpc")

    def serve(self, binary, config, env=None):
        server = Server(binary, config, env)
        self.addCleanup(server.stop)
        channel = self.grpc.insecure_channel(server.address)
        self.addCleanup(channel.close)
        self.grpc.channel_ready_future(channel).result(timeout=10)
        health = self.health_grpc.HealthStub(channel)
        # A backend may take a moment to load (health stays NOT_SERVING until then): poll, bounded.
        for _ in range(300):
            reply = health.Check(self.health.HealthCheckRequest(service=""), timeout=5)
            if reply.status == self.health.HealthCheckResponse.SERVING:
                break
            time.sleep(0.1)
        self.assertEqual(reply.status, self.health.HealthCheckResponse.SERVING)
        return channel

    def test_arm_gateway(self):
        pb = importlib.import_module("exs2d.arm.v1.arm_gateway_pb2")
        rpc = importlib.import_module("exs2d.arm.v1.arm_gateway_pb2_grpc")
        channel = self.serve("exs2d_arm_gateway", "services/arm_gateway/config.yaml",
                             {"EXS2D_ARM_GATEWAY_BACKEND": "fake"})
        arms = rpc.ArmGatewayServiceStub(channel).ListArms(pb.ListArmsRequest(), timeout=10)
        self.assertEqual(sorted(a.name for a in arms.arms), ["left", "right"])
        self.assertEqual(len(arms.arms[0].joint_positions_rad), 6)

    def test_grounding(self):
        pb = importlib.import_module("exs2d.grounding.v1.grounding_pb2")
        rpc = importlib.import_module("exs2d.grounding.v1.grounding_pb2_grpc")
        channel = self.serve("exs2d_grounding", "services/grounding/config.yaml")
        with self.assertRaises(self.grpc.RpcError) as error:
            rpc.GroundingServiceStub(channel).DescribeScene(pb.DescribeSceneRequest(), timeout=10)
        self.assertEqual(error.exception.code(), self.grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("observation", error.exception.details())

    def test_subtask_generator(self):
        pb = importlib.import_module("exs2d.subtask.v1.subtask_generator_pb2")
        rpc = importlib.import_module("exs2d.subtask.v1.subtask_generator_pb2_grpc")
        common = importlib.import_module("exs2d.common.v1.scene_pb2")
        channel = self.serve("exs2d_subtask_generator", "services/subtask_generator/config.yaml")
        request = pb.GenerateSubtasksRequest(instruction="put the blocks in the bowls with matching colors")
        for color in ("red", "blue"):
            request.scene.objects.add(id=f"block_{color}", category=common.OBJECT_CATEGORY_BLOCK, color=color)
            request.scene.objects.add(id=f"bowl_{color}", category=common.OBJECT_CATEGORY_BOWL, color=color)
        reply = rpc.SubtaskServiceStub(channel).GenerateSubtasks(request, timeout=10)
        self.assertEqual(len(reply.dag.subtasks), 2)
        self.assertEqual({s.pick.color for s in reply.dag.subtasks}, {"red", "blue"})

    def test_coordinator(self):
        pb = importlib.import_module("exs2d.coordination.v1.coordination_pb2")
        rpc = importlib.import_module("exs2d.coordination.v1.coordination_pb2_grpc")
        channel = self.serve("exs2d_coordinator", "services/coordinator/config.yaml")
        request = pb.ComputeLevelsRequest()
        request.dag.subtasks.add(id="a")
        request.dag.subtasks.add(id="b", predecessors=["a"])
        reply = rpc.CoordinationServiceStub(channel).ComputeLevels(request, timeout=10)
        self.assertEqual([list(level.subtask_ids) for level in reply.levels], [["a"], ["b"]])
        self.assertEqual(list(reply.ready_subtask_ids), ["a"])

    def test_orchestrator(self):
        pb = importlib.import_module("exs2d.orchestrator.v1.orchestrator_pb2")
        rpc = importlib.import_module("exs2d.orchestrator.v1.orchestrator_pb2_grpc")
        channel = self.serve("exs2d_orchestrator", "services/orchestrator/config.yaml",
                             {"EXS2D_ORCHESTRATOR_STORE_PATH": ":memory:"})
        reply = rpc.OrchestratorServiceStub(channel).ListTasks(pb.ListTasksRequest(page_size=5), timeout=10)
        self.assertEqual(len(reply.tasks), 0)
        with self.assertRaises(self.grpc.RpcError) as error:
            rpc.OrchestratorServiceStub(channel).GetTask(pb.GetTaskRequest(task_id="nope"), timeout=10)
        self.assertEqual(error.exception.code(), self.grpc.StatusCode.NOT_FOUND)


if __name__ == "__main__":
    unittest.main(verbosity=2)
