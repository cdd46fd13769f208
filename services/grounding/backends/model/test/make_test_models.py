#!/usr/bin/python3
"""Builds the tiny ONNX models the model-backend tests run for real (OpenCV DNN, and the fake KServe server).

Each honours the tensor contract of services/grounding/backends/model/model_contracts.h with small, known
weights, so its answers can be computed by hand:
  detector.onnx   pixel_values [1,3,S,S] -> image_class_embeds [1,N,3] (mean normalised colour of each PxP
                  patch), logit_shift [1,N,1] = SHIFT, logit_scale [1,N,1] = SCALE, pred_boxes [1,N,4]
                  (each patch's centre, BOX_PATCHES patches wide).
  segmenter.onnx  image [1,3,S,S], box [1,4] -> masks [1,1,S,S] = max_c |image_c - table_c| - 0.5 (anything
                  not table-coloured), iou_predictions [1,1] = 0.9.
  pick.onnx       rgbd [1,6,320,160] -> pick_logits [1,1,320,160] = 5x5 mean of the height channels.
  place.onnx      rgbd, pick_px [1,2] -> place_logits [1,R,320,160] = -(5x5 mean height) - 0.01 |k - K0|
                  (and pick_px_echo [1,2], an extra output that consumes pick_px).
  query_embeddings.json: "<colour> <category>" -> the colour in CLIP normalisation (D = 3).
Usage: make_test_models.py OUT_DIR
"""
import json
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

DETECTOR_SIZE = 256
PATCH = 4
BOX_PATCHES = 7
SHIFT = -0.8
SCALE = 20.0
SEGMENTER_SIZE = 256
ROWS, COLS, ROTATIONS, K0 = 320, 160, 36, 3
CLIP_MEAN = [0.48145466, 0.4578275, 0.40821073]
CLIP_STD = [0.26862954, 0.26130258, 0.27577711]
SAM_MEAN = [123.675, 116.28, 103.53]
SAM_STD = [58.395, 57.12, 57.375]
TABLE_RGB = [64, 64, 64]
PALETTE = {"blue": (78, 121, 167), "red": (255, 87, 89), "green": (89, 169, 79), "orange": (242, 142, 43),
           "yellow": (237, 201, 72), "purple": (176, 122, 161), "pink": (255, 157, 167),
           "cyan": (118, 183, 178), "brown": (156, 117, 95), "gray": (186, 176, 172), "white": (255, 255, 255)}
CATEGORIES = ["block", "bowl", "zone", "letter", "piece"]


def const(name, array):
    return numpy_helper.from_array(np.asarray(array, dtype=np.float32), name)


def save(graph, path):
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 6
    onnx.checker.check_model(model)
    onnx.save(model, path)


def detector(path):
    grid = DETECTOR_SIZE // PATCH
    n = grid * grid
    boxes = np.zeros((1, n, 4), dtype=np.float32)
    for r in range(grid):
        for c in range(grid):
            boxes[0, r * grid + c] = [(c + 0.5) / grid, (r + 0.5) / grid, BOX_PATCHES / grid, BOX_PATCHES / grid]
    zero_w = np.zeros((1, 3, 1, 1), dtype=np.float32)
    nodes = [
        helper.make_node("AveragePool", ["pixel_values"], ["pooled"], kernel_shape=[PATCH, PATCH],
                         strides=[PATCH, PATCH]),
        helper.make_node("Reshape", ["pooled", "flat3"], ["flat"]),
        helper.make_node("Transpose", ["flat"], ["image_class_embeds"], perm=[0, 2, 1]),
        helper.make_node("Conv", ["pooled", "zero_w", "shift"], ["shift_map"], kernel_shape=[1, 1]),
        helper.make_node("Reshape", ["shift_map", "flat1"], ["shift_flat"]),
        helper.make_node("Transpose", ["shift_flat"], ["logit_shift"], perm=[0, 2, 1]),
        helper.make_node("Conv", ["pooled", "zero_w", "scale"], ["scale_map"], kernel_shape=[1, 1]),
        helper.make_node("Reshape", ["scale_map", "flat1"], ["scale_flat"]),
        helper.make_node("Transpose", ["scale_flat"], ["logit_scale"], perm=[0, 2, 1]),
        helper.make_node("Conv", ["pooled", "zero_w4", "zero4"], ["box_zero"], kernel_shape=[1, 1]),
        helper.make_node("Add", ["box_zero", "boxes"], ["box_map"]),
        helper.make_node("Reshape", ["box_map", "flat4"], ["box_flat"]),
        helper.make_node("Transpose", ["box_flat"], ["pred_boxes"], perm=[0, 2, 1]),
    ]
    box_map = boxes[0].T.reshape(1, 4, grid, grid)
    graph = helper.make_graph(
        nodes, "owlvit_contract_test",
        [helper.make_tensor_value_info("pixel_values", TensorProto.FLOAT, [1, 3, DETECTOR_SIZE, DETECTOR_SIZE])],
        [helper.make_tensor_value_info("image_class_embeds", TensorProto.FLOAT, [1, n, 3]),
         helper.make_tensor_value_info("logit_shift", TensorProto.FLOAT, [1, n, 1]),
         helper.make_tensor_value_info("logit_scale", TensorProto.FLOAT, [1, n, 1]),
         helper.make_tensor_value_info("pred_boxes", TensorProto.FLOAT, [1, n, 4])],
        [numpy_helper.from_array(np.array([1, 3, n], dtype=np.int64), "flat3"),
         numpy_helper.from_array(np.array([1, 1, n], dtype=np.int64), "flat1"),
         numpy_helper.from_array(np.array([1, 4, n], dtype=np.int64), "flat4"),
         const("zero_w", zero_w), const("zero_w4", np.zeros((4, 3, 1, 1))), const("zero4", np.zeros(4)),
         const("shift", [SHIFT]), const("scale", [SCALE]), const("boxes", box_map)])
    save(graph, path)


def segmenter(path):
    table = [(TABLE_RGB[i] - SAM_MEAN[i]) / SAM_STD[i] for i in range(3)]
    nodes = [
        helper.make_node("Sub", ["image", "table"], ["diff"]),
        helper.make_node("Abs", ["diff"], ["absdiff"]),
        helper.make_node("ReduceMax", ["absdiff"], ["peak"], axes=[1], keepdims=1),
        helper.make_node("Sub", ["peak", "half"], ["masks"]),
        helper.make_node("ReduceMean", ["box"], ["box_mean"], axes=[1], keepdims=1),
        helper.make_node("Mul", ["box_mean", "zero"], ["box_zero"]),
        helper.make_node("Add", ["box_zero", "iou"], ["iou_predictions"]),
    ]
    graph = helper.make_graph(
        nodes, "sam_contract_test",
        [helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, SEGMENTER_SIZE, SEGMENTER_SIZE]),
         helper.make_tensor_value_info("box", TensorProto.FLOAT, [1, 4])],
        [helper.make_tensor_value_info("masks", TensorProto.FLOAT, [1, 1, SEGMENTER_SIZE, SEGMENTER_SIZE]),
         helper.make_tensor_value_info("iou_predictions", TensorProto.FLOAT, [1, 1])],
        [const("table", np.array(table).reshape(1, 3, 1, 1)), const("half", [0.5]), const("zero", [0.0]),
         const("iou", [0.9])])
    save(graph, path)


def height_conv_weights(out_channels, sign):
    w = np.zeros((out_channels, 6, 5, 5), dtype=np.float32)
    w[:, 3:6, :, :] = sign / (3.0 * 25.0)
    return w


def pick(path):
    nodes = [helper.make_node("Conv", ["rgbd", "w", "b"], ["pick_logits"], kernel_shape=[5, 5], pads=[2, 2, 2, 2])]
    graph = helper.make_graph(
        nodes, "cliport_pick_contract_test",
        [helper.make_tensor_value_info("rgbd", TensorProto.FLOAT, [1, 6, ROWS, COLS])],
        [helper.make_tensor_value_info("pick_logits", TensorProto.FLOAT, [1, 1, ROWS, COLS])],
        [const("w", height_conv_weights(1, 1.0)), const("b", [0.0])])
    save(graph, path)


def place(path):
    bias = [-0.01 * abs(k - K0) for k in range(ROTATIONS)]
    # pick_px is part of the contract; this test model only echoes it on an extra output (extra outputs are
    # allowed and ignored; OpenCV 4.6 can neither broadcast two runtime tensors of different ranks nor load a
    # graph input nothing consumes).
    nodes = [helper.make_node("Conv", ["rgbd", "w", "b"], ["place_logits"], kernel_shape=[5, 5], pads=[2, 2, 2, 2]),
             helper.make_node("Mul", ["pick_px", "one"], ["pick_px_echo"])]
    graph = helper.make_graph(
        nodes, "cliport_place_contract_test",
        [helper.make_tensor_value_info("rgbd", TensorProto.FLOAT, [1, 6, ROWS, COLS]),
         helper.make_tensor_value_info("pick_px", TensorProto.FLOAT, [1, 2])],
        [helper.make_tensor_value_info("place_logits", TensorProto.FLOAT, [1, ROTATIONS, ROWS, COLS]),
         helper.make_tensor_value_info("pick_px_echo", TensorProto.FLOAT, [1, 2])],
        [const("w", height_conv_weights(ROTATIONS, -1.0)), const("b", bias), const("one", [1.0])])
    save(graph, path)


def embeddings(path):
    table = {}
    for name, rgb in PALETTE.items():
        vector = [(rgb[i] / 255.0 - CLIP_MEAN[i]) / CLIP_STD[i] for i in range(3)]
        for category in CATEGORIES:
            table[f"{name} {category}"] = vector
    with open(path, "w") as f:
        json.dump({"dim": 3, "queries": table}, f, indent=1)


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    detector(os.path.join(out, "detector.onnx"))
    segmenter(os.path.join(out, "segmenter.onnx"))
    pick(os.path.join(out, "pick.onnx"))
    place(os.path.join(out, "place.onnx"))
    embeddings(os.path.join(out, "query_embeddings.json"))


if __name__ == "__main__":
    main()
