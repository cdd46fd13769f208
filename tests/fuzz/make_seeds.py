#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz (corpus/<target>/): small valid inputs of each format, from which
libFuzzer mutates. Run from the repository root: python3 tests/fuzz/make_seeds.py. Protobuf messages are
encoded by hand (tag, varint, length) so that no generated Python module is needed."""
import json
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def write(target, name, data):
    folder = os.path.join(ROOT, target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


def field_bytes(number, payload):
    payload = payload.encode() if isinstance(payload, str) else payload
    return varint(number << 3 | 2) + varint(len(payload)) + payload


def field_varint(number, value):
    return varint(number << 3) + varint(value)


def field_double(number, value):
    return varint(number << 3 | 1) + struct.pack("<d", value)


def png_rgb(width, height, pixel=(200, 30, 30)):
    raw = b"".join(b"\x00" + bytes(pixel) * width for _ in range(height))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


# request_validator: byte 0 picks the RPC (arm 0-10, grounding 11-15, subtask 16-18, coordination 19-21,
# orchestrator 22-27), the rest is the request.
vector = field_double(1, 0.04) + field_double(2, 0.04) + field_double(3, 0.04)
se2 = field_double(2, 0.3) + field_double(4, 0.5)
scene_object = field_bytes(1, "block_red_0") + field_varint(2, 1) + field_bytes(3, "red") + field_bytes(5, se2) + \
    field_double(6, 0.04) + field_bytes(7, vector)
scene = field_bytes(1, scene_object) + field_bytes(1, scene_object) + field_bytes(2, "two red blocks")
write("request_validator", "generate_subtasks", bytes([16]) + field_bytes(2, scene) + field_bytes(3, "put the blocks in the bowls"))
subtask = field_bytes(1, "s2") + field_bytes(2, "put it there") + field_bytes(5, "s1")
action = field_bytes(1, "s1") + field_double(5, 0.9) + field_double(6, 0.04) + field_double(7, 0.04)
write("request_validator", "plan_round", bytes([20]) + field_bytes(1, field_bytes(1, subtask)) + field_bytes(3, action))
point = field_double(1, 0.5) + field_bytes(2, struct.pack("<3d", 0.1, 0.2, 0.3)) + field_bytes(3, struct.pack("<3d", 0, 0, 0))
trajectory = field_bytes(1, field_bytes(1, "left") + field_bytes(3, point) + field_bytes(3, point)) + field_double(2, 1.0)
write("request_validator", "execute_round", bytes([3]) + field_bytes(2, "r1") + field_bytes(3, trajectory))
episode = field_bytes(1, "blocks-in-bowls") + field_varint(2, 7) + field_varint(3, 2)
write("request_validator", "execute_task", bytes([22]) + field_bytes(3, episode) + field_bytes(4, field_double(5, 60.0)) +
      field_bytes(5, "req-1"))
write("request_validator", "list_tasks", bytes([25]) + field_varint(1, 3) + field_bytes(99, "unknown field"))

# pro630_reply_reader: byte 0 = shape (bit 0: flag) and command ((b >> 1) % 6), byte 1 = segment length - 1.
write("pro630_reply_reader", "angles", b"\x00\x04get_angles:[0.0, -90.0, 90.0, 0.0, 90.0, 0.0]")
write("pro630_reply_reader", "state_check", b"\x03\x00state_check:1")
write("pro630_reply_reader", "stale_then_ok", b"\x04\x07get_angles:[1]set_angles:[ok]")
write("pro630_reply_reader", "error_text", b"\x00\x10get_angles:error robot not powered")

# model_reply: OpenAI chat completion bodies whose content is a plan.
plan = {"subtasks": [{"id": "s1", "text": "put the red block in the red bowl", "pick": "block_red_0",
                      "target": "bowl_red_0", "predecessors": []},
                     {"id": "s2", "text": "put the blue block on the zone", "pick": "block_blue_0",
                      "target": "zone_0", "predecessors": ["s1"]}]}
def completion(content):
    return json.dumps({"id": "c1", "object": "chat.completion",
                       "choices": [{"index": 0, "message": {"role": "assistant", "content": content},
                                    "finish_reason": "stop"}]})
write("model_reply", "plan", completion(json.dumps(plan)))
write("model_reply", "plan_in_fence", completion("<think>easy</think>Here:\n```json\n" + json.dumps(plan) + "\n```"))
write("model_reply", "error", json.dumps({"error": {"message": "model not loaded", "type": "server_error"}}))
write("model_reply", "parts", json.dumps({"choices": [{"message": {"content": [{"type": "text", "text": json.dumps(plan)}]}}]}))

# image_decode: byte 0 = encoding (0 PNG, 1 JPEG, 2 RAW_RGB8, 3 RAW_DEPTH_F32, 4 RAW_DEPTH_U16_MM), 1-2 = size.
write("image_decode", "png_4x3", bytes([0, 4, 3]) + png_rgb(4, 3))
write("image_decode", "rgb8_2x2", bytes([2, 2, 2]) + bytes(range(12)))
write("image_decode", "depth_f32_2x2", bytes([3, 2, 2]) + struct.pack("<4f", 0.5, 0.0, float("nan"), 1.25))
write("image_decode", "depth_u16_2x2", bytes([4, 2, 2]) + struct.pack("<4H", 500, 0, 1000, 65535))

# observation_decode: exs2d.common.v1.Observation.
def image(width, height, encoding, data):
    return field_varint(1, width) + field_varint(2, height) + field_varint(3, encoding) + field_bytes(4, data)
intrinsics = field_varint(1, 4) + field_varint(2, 3) + field_double(3, 4.0) + field_double(4, 4.0) + \
    field_double(5, 2.0) + field_double(6, 1.5) + field_double(7, 0.1) + field_double(8, 2.0)
pose = field_bytes(2, field_double(3, 1.0)) + field_bytes(3, field_double(1, 0.0) + field_double(2, 1.0))
observation = field_bytes(1, image(4, 3, 3, bytes(36))) + field_bytes(2, image(4, 3, 4, struct.pack("<12f", *([0.9] * 12)))) + \
    field_bytes(3, intrinsics) + field_bytes(4, pose) + field_bytes(6, "sim_default")
write("observation_decode", "raw", observation)
write("observation_decode", "png_color", field_bytes(1, image(4, 3, 1, png_rgb(4, 3))) + observation[len(field_bytes(1, image(4, 3, 3, bytes(36)))):])

# instruction_parser
for i, text in enumerate(["put the blocks in the bowls with matching colors",
                          "stack all the blocks on the green zone",
                          "put the E letters on the left side, mirrored",
                          "put the red block in the blue bowl and the green block in the red bowl",
                          "put every kit piece in its hole"]):
    write("instruction_parser", "instruction_%d" % i, text)

# config_yaml: the shipped service configs.
repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
for service in ["orchestrator", "arm_gateway", "grounding", "coordinator", "subtask_generator"]:
    with open(os.path.join(repo, "services", service, "config.yaml"), "rb") as f:
        write("config_yaml", service, f.read())

# kserve_response: ModelInferResponse (outputs = 5: name 1, datatype 2, shape 3 packed, contents 5 with
# fp32_contents 6 packed; raw_output_contents = 6).
def packed_int64(number, values):
    return field_bytes(number, b"".join(varint(v) for v in values))


def infer_output(name, shape, fp32=None):
    body = field_bytes(1, name) + field_bytes(2, "FP32") + packed_int64(3, shape)
    if fp32 is not None:
        body += field_bytes(5, field_bytes(6, struct.pack("<%df" % len(fp32), *fp32)))
    return field_bytes(5, body)


logits = [0.5, -1.0, 2.0, 0.25, 0.0, 3.5]
masks = [0.0, 1.0, 1.0, 0.0]
write("kserve_response", "raw",
      field_bytes(1, "owlvit") + infer_output("logits", [1, 2, 3]) + infer_output("masks", [1, 2, 2]) +
      field_bytes(6, struct.pack("<6f", *logits)) + field_bytes(6, struct.pack("<4f", *masks)))
write("kserve_response", "typed",
      field_bytes(1, "owlvit") + infer_output("masks", [2, 2], masks) + infer_output("logits", [6], logits))
