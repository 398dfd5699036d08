#!/usr/bin/env python3
"""Builds the tiny ONNX models the perception tests run (a few KB each).

Usage: python3 tests/models/make_models.py [OUT_DIR]   (default: this script's directory)

The models are deterministic functions of the input colours so that tests can predict
every output pixel. The output is byte-identical for the same `onnx` version (a test
checks this), so regenerate and commit the .onnx files together with this script.

- seg.onnx: image f32 NCHW [1,3,h,w] (values 0..1) -> logits [1,4,h/2,w/2]:
  classes 0,1,2 = red, green, blue channel; class 3 = constant 0.5 (dark pixels).
  A 1x1 convolution with stride 2, so the logits are half the input size.
- seg_u8_nhwc.onnx: the same classifier on image u8 NHWC [1,h,w,3] (values 0..255),
  at full resolution: logits [1,4,h,w].
- det.onnx: image f32 NCHW [1,3,h,w] -> boxes [1,4,4] (xyxy, normalised), scores [1,4],
  labels [1,4] (int64). Boxes and labels are constants; the first score is the image's
  mean red value, the others are constants 0.9 (class 1), 0.8 (class 1, overlapping the
  0.9 box: NMS removes it) and 0.1 (class 0, below any sensible threshold).
- depth.onnx: image f32 NCHW [1,3,h,w] -> depth [1,1,h,w] = 1 + 9 * red (metres).
- fixed64.onnx: seg's classifier with a fixed input size [1,3,64,64] (for shape checks).
"""

import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OPSET = 17
IR_VERSION = 8


def save(graph, path):
    model = helper.make_model(
        graph,
        producer_name="synapse-tests",
        producer_version="1",
        opset_imports=[helper.make_opsetid("", OPSET)],
    )
    model.ir_version = IR_VERSION
    onnx.checker.check_model(model)
    with open(path, "wb") as f:
        f.write(model.SerializeToString(deterministic=True))


def classifier_weights():
    w = np.zeros((4, 3, 1, 1), dtype=np.float32)
    for c in range(3):
        w[c, c, 0, 0] = 1.0
    b = np.array([0.0, 0.0, 0.0, 0.5], dtype=np.float32)
    return numpy_helper.from_array(w, "W"), numpy_helper.from_array(b, "B")


def seg(path, dims, stride):
    w, b = classifier_weights()
    node = helper.make_node("Conv", ["image", "W", "B"], ["logits"], strides=[stride, stride])
    out_dims = ["n", 4, "oh", "ow"]
    graph = helper.make_graph(
        [node],
        "segmentation",
        [helper.make_tensor_value_info("image", TensorProto.FLOAT, dims)],
        [helper.make_tensor_value_info("logits", TensorProto.FLOAT, out_dims)],
        initializer=[w, b],
    )
    save(graph, path)


def seg_u8_nhwc(path):
    w, b = classifier_weights()
    scale = numpy_helper.from_array(np.array(1.0 / 255.0, dtype=np.float32), "S")
    nodes = [
        helper.make_node("Cast", ["pixels"], ["f"], to=TensorProto.FLOAT),
        helper.make_node("Mul", ["f", "S"], ["unit"]),
        helper.make_node("Transpose", ["unit"], ["nchw"], perm=[0, 3, 1, 2]),
        helper.make_node("Conv", ["nchw", "W", "B"], ["logits"]),
    ]
    graph = helper.make_graph(
        nodes,
        "segmentation_u8_nhwc",
        [helper.make_tensor_value_info("pixels", TensorProto.UINT8, ["n", "h", "w", 3])],
        [helper.make_tensor_value_info("logits", TensorProto.FLOAT, ["n", 4, "h", "w"])],
        initializer=[w, b, scale],
    )
    save(graph, path)


def det(path):
    boxes = np.array(
        [[[0.25, 0.5, 0.5, 1.0], [0.6, 0.1, 0.9, 0.4], [0.62, 0.12, 0.9, 0.42], [0.0, 0.0, 0.1, 0.1]]],
        dtype=np.float32,
    )
    labels = np.array([[0, 1, 1, 0]], dtype=np.int64)
    rest = np.array([[0.9, 0.8, 0.1]], dtype=np.float32)
    nodes = [
        helper.make_node("Constant", [], ["boxes"], value=numpy_helper.from_array(boxes)),
        helper.make_node("Constant", [], ["labels"], value=numpy_helper.from_array(labels)),
        helper.make_node("Constant", [], ["rest"], value=numpy_helper.from_array(rest)),
        helper.make_node("Slice", ["image", "c0", "c1", "axis1"], ["red"]),
        helper.make_node("ReduceMean", ["red"], ["red_mean"], keepdims=0),
        helper.make_node("Reshape", ["red_mean", "shape11"], ["first"]),
        helper.make_node("Concat", ["first", "rest"], ["scores"], axis=1),
    ]
    inits = [
        numpy_helper.from_array(np.array([0], dtype=np.int64), "c0"),
        numpy_helper.from_array(np.array([1], dtype=np.int64), "c1"),
        numpy_helper.from_array(np.array([1], dtype=np.int64), "axis1"),
        numpy_helper.from_array(np.array([1, 1], dtype=np.int64), "shape11"),
    ]
    graph = helper.make_graph(
        nodes,
        "detection",
        [helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, "h", "w"])],
        [
            helper.make_tensor_value_info("boxes", TensorProto.FLOAT, [1, 4, 4]),
            helper.make_tensor_value_info("scores", TensorProto.FLOAT, [1, 4]),
            helper.make_tensor_value_info("labels", TensorProto.INT64, [1, 4]),
        ],
        initializer=inits,
    )
    save(graph, path)


def depth(path):
    w = np.zeros((1, 3, 1, 1), dtype=np.float32)
    w[0, 0, 0, 0] = 9.0
    b = np.array([1.0], dtype=np.float32)
    node = helper.make_node("Conv", ["image", "W", "B"], ["depth"])
    graph = helper.make_graph(
        [node],
        "depth",
        [helper.make_tensor_value_info("image", TensorProto.FLOAT, ["n", 3, "h", "w"])],
        [helper.make_tensor_value_info("depth", TensorProto.FLOAT, ["n", 1, "h", "w"])],
        initializer=[numpy_helper.from_array(w, "W"), numpy_helper.from_array(b, "B")],
    )
    save(graph, path)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    os.makedirs(out, exist_ok=True)
    seg(os.path.join(out, "seg.onnx"), ["n", 3, "h", "w"], 2)
    seg_u8_nhwc(os.path.join(out, "seg_u8_nhwc.onnx"))
    det(os.path.join(out, "det.onnx"))
    depth(os.path.join(out, "depth.onnx"))
    seg(os.path.join(out, "fixed64.onnx"), [1, 3, 64, 64], 1)


if __name__ == "__main__":
    main()
