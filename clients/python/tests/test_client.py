"""exs2d_client against the real services (tools/stack.sh): the event stream protocol (task id, contiguous
sequence numbers, accepted first and finished last), resumption with WatchTask, GetTask/ListTasks agreeing
with the stream, idempotent client request ids, NOT_FOUND for unknown tasks and bearer-token auth.

Run by ctest (clients.python); by hand:
    EXS2D_BINARY_DIR=build PYTHONPATH=clients/python /usr/bin/python3 -m unittest discover -s clients/python/tests
"""
import os
import sys
import unittest
import uuid

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import grpc  # noqa: E402

from exs2d_client import Client  # noqa: E402
from stack_fixture import Stack, TOKEN  # noqa: E402

EPISODE = {"family": "blocks-in-bowls", "seed": "3", "split": "TASK_SPLIT_TRAIN"}
OPTIONS = {"max_rounds": 8}


class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stack = Stack(grounding_replicas=2)
        cls.client = Client(cls.stack.address, token=TOKEN, timeout_s=30)
        cls.request_id = "py-" + uuid.uuid4().hex
        cls.events = list(cls.client.execute(sim_episode=EPISODE, options=OPTIONS,
                                             client_request_id=cls.request_id, timeout_s=240))

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.stack.stop()

    def test_stream_is_one_task_with_contiguous_sequence_numbers(self):
        self.assertGreaterEqual(len(self.events), 2)
        task_ids = {e.task_id for e in self.events}
        self.assertEqual(len(task_ids), 1)
        self.assertTrue(next(iter(task_ids)))
        self.assertEqual([e.sequence for e in self.events], list(range(1, len(self.events) + 1)))
        self.assertEqual(self.events[0].WhichOneof("event"), "accepted")
        self.assertEqual(self.events[-1].WhichOneof("event"), "finished")
        kinds = [e.WhichOneof("event") for e in self.events]
        self.assertEqual(kinds.count("finished"), 1)

    def test_get_task_agrees_with_the_stream(self):
        task = self.client.get(self.events[0].task_id)
        self.assertEqual(task.task_id, self.events[0].task_id)
        self.assertEqual(task.client_request_id, self.request_id)
        self.assertEqual(task.status, self.events[-1].finished.status)
        self.assertEqual(task.last_sequence, self.events[-1].sequence)
        self.assertEqual(task.request.sim_episode.family, EPISODE["family"])

    def test_watch_replays_the_events_after_a_sequence_number(self):
        after = min(2, len(self.events) - 1)
        replay = list(self.client.watch(self.events[0].task_id, after_sequence=after, timeout_s=60))
        self.assertEqual([e.SerializeToString() for e in replay],
                         [e.SerializeToString() for e in self.events[after:]])

    def test_repeated_client_request_id_attaches_to_the_same_task(self):
        again = list(self.client.execute(sim_episode=EPISODE, options=OPTIONS, client_request_id=self.request_id,
                                         timeout_s=60))
        self.assertEqual({e.task_id for e in again}, {self.events[0].task_id})
        self.assertEqual(again[-1].finished.status, self.events[-1].finished.status)

    def test_list_contains_the_task(self):
        ids = [t.task_id for t in self.client.list_all(page_size=1)]
        self.assertIn(self.events[0].task_id, ids)
        self.assertEqual(len(ids), len(set(ids)))
        status = self.client.pb.TaskStatus.Name(self.events[-1].finished.status)
        self.assertIn(self.events[0].task_id, [t.task_id for t in self.client.list_all(status=status)])

    def test_unknown_task_is_not_found(self):
        for call in (lambda: self.client.get("no-such-task"), lambda: self.client.cancel("no-such-task"),
                     lambda: list(self.client.watch("no-such-task", timeout_s=10))):
            with self.assertRaises(grpc.RpcError) as caught:
                call()
            self.assertEqual(caught.exception.code(), grpc.StatusCode.NOT_FOUND)

    def test_calls_without_the_token_are_unauthenticated(self):
        for token in (None, "wrong-token"):
            with Client(self.stack.address, token=token) as anonymous:
                with self.assertRaises(grpc.RpcError) as caught:
                    anonymous.get(self.events[0].task_id)
                self.assertEqual(caught.exception.code(), grpc.StatusCode.UNAUTHENTICATED)

    def test_request_without_instruction_or_episode_is_invalid_argument(self):
        with self.assertRaises(grpc.RpcError) as caught:
            list(self.client.execute("", timeout_s=30))
        self.assertEqual(caught.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)


class ClientOptionsTest(unittest.TestCase):
    def test_inconsistent_options_are_rejected_before_connecting(self):
        with self.assertRaises(ValueError):
            Client("")
        with self.assertRaises(ValueError):
            Client("127.0.0.1:1", token="a", token_file="b")
        with self.assertRaises(ValueError):
            Client("127.0.0.1:1", cert_file="c.pem")

    def test_unreachable_server_is_unavailable(self):
        with Client("127.0.0.1:1", timeout_s=5) as client:
            with self.assertRaises(grpc.RpcError) as caught:
                client.get("x")
            self.assertEqual(caught.exception.code(), grpc.StatusCode.UNAVAILABLE)


if __name__ == "__main__":
    unittest.main()
