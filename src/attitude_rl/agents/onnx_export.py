"""ONNX model of a policy file: the same observation -> action function as the compiled forward pass
(:class:`attitude_rl.policy.compiled.CompiledPolicy`), built node by node from the arrays (no tracing), in
float64. Inputs: ``obs`` (N, in) for ``flat`` features; ``observation``, ``achieved_goal``, ``desired_goal`` for
``goal_error``. Output: ``action`` (N, n_wheels), float64. Needs the ``onnx`` extra (``pip install onnx
onnxruntime``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from attitude_rl.policy.compiled import PolicyArrays

OPSET = 17


class _Graph:
    def __init__(self):
        self.nodes, self.inits, self._n = [], [], 0

    def const(self, value, name=None) -> str:
        from onnx import numpy_helper

        self._n += 1
        name = name or f"c{self._n}"
        arr = np.asarray(value)
        arr = arr.astype(np.int64) if arr.dtype.kind in "iu" else arr.astype(np.float64)
        self.inits.append(numpy_helper.from_array(arr, name))
        return name

    def op(self, kind: str, *inputs: str, **attrs) -> str:
        from onnx import helper

        self._n += 1
        out = f"{kind.lower()}{self._n}"
        self.nodes.append(helper.make_node(kind, list(inputs), [out], **attrs))
        return out


def _goal_error(g: _Graph, arrays: PolicyArrays) -> str:
    """``[scaled sigma_BR(achieved[3:6], desired[3:6]), observation]`` as in the compiled pass."""
    from onnx import TensorProto

    dbl = TensorProto.DOUBLE
    sl = lambda x: g.op("Slice", g.op("Cast", x, to=dbl), g.const([3]), g.const([6]), g.const([1]))  # noqa: E731
    s1, s2 = sl("achieved_goal"), sl("desired_goal")
    ax = g.const([1])
    dot = lambda a, b: g.op("ReduceSum", g.op("Mul", a, b), ax, keepdims=1)  # noqa: E731
    one, two = g.const(1.0), g.const(2.0)
    n1, n2 = dot(s1, s1), dot(s2, s2)
    den = g.op("Add", g.op("Add", one, g.op("Mul", n1, n2)), g.op("Mul", two, dot(s1, s2)))
    near = g.op("Less", g.op("Abs", den), g.const(1e-5))
    s1 = g.op("Where", near, g.op("Neg", g.op("Div", s1, g.op("Max", n1, g.const(1e-30)))), s1)
    n1 = dot(s1, s1)
    den = g.op("Add", g.op("Add", one, g.op("Mul", n1, n2)), g.op("Mul", two, dot(s1, s2)))
    i120, i201 = g.const([1, 2, 0]), g.const([2, 0, 1])
    cross = g.op("Sub", g.op("Mul", g.op("Gather", s1, i120, axis=1), g.op("Gather", s2, i201, axis=1)),
                 g.op("Mul", g.op("Gather", s1, i201, axis=1), g.op("Gather", s2, i120, axis=1)))
    num = g.op("Add", g.op("Sub", g.op("Mul", g.op("Sub", one, n2), s1), g.op("Mul", g.op("Sub", one, n1), s2)),
               g.op("Mul", two, cross))
    out = g.op("Div", num, den)
    oo = dot(out, out)
    out = g.op("Where", g.op("Greater", oo, one), g.op("Neg", g.op("Div", out, oo)), out)
    x = g.op("Div", out, g.const(arrays.sigma_resolution))  # asinh(x) = sign(x) log(|x| + sqrt(x^2 + 1))
    ax_ = g.op("Abs", x)
    asinh = g.op("Mul", g.op("Sign", x), g.op("Log", g.op("Add", ax_, g.op("Sqrt", g.op("Add", g.op("Mul", ax_, ax_),
                                                                                              one)))))
    err = g.op("Mul", asinh, g.const(1.0 / math.asinh(1.0 / arrays.sigma_resolution)))
    err = g.op("Min", g.op("Max", err, g.const(-arrays.obs_clip)), g.const(arrays.obs_clip))
    err = g.op("Cast", g.op("Cast", err, to=TensorProto.FLOAT), to=dbl)  # float32-rounded, as the compiled pass
    return g.op("Concat", err, g.op("Cast", "observation", to=dbl), axis=1)


def build_onnx(arrays: PolicyArrays):
    """The ``onnx.ModelProto`` of ``arrays``."""
    import onnx
    from onnx import TensorProto, helper

    g = _Graph()
    if arrays.features == "flat":
        inputs = [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", arrays.in_dim])]
        x = g.op("Cast", "obs", to=TensorProto.DOUBLE)
    else:
        n_obs = arrays.in_dim - 3
        inputs = [helper.make_tensor_value_info("observation", TensorProto.FLOAT, ["N", n_obs]),
                  helper.make_tensor_value_info("achieved_goal", TensorProto.FLOAT, ["N", 9]),
                  helper.make_tensor_value_info("desired_goal", TensorProto.FLOAT, ["N", 9])]
        x = _goal_error(g, arrays)
    h = g.op("Unsqueeze", x, g.const([0]))  # (1, N, in), broadcast over the heads
    for W, b, act in arrays.layers:
        h = g.op("Add", g.op("MatMul", h, g.const(W)), g.const(b[:, None, :]))
        if act == "relu":
            h = g.op("Relu", h)
        elif act == "tanh":
            h = g.op("Tanh", h)
    h = g.op("Transpose", h, perm=[1, 0, 2])  # (N, heads, out): each head's outputs side by side
    y = g.op("Reshape", h, g.const([0, arrays.action_dim]))
    low, high = g.const(arrays.action_low), g.const(arrays.action_high)
    if arrays.output == "unscale":
        half = g.op("Mul", g.const(0.5), g.op("Add", y, g.const(1.0)))
        y = g.op("Add", low, g.op("Mul", half, g.op("Sub", high, low)))
    else:
        y = g.op("Min", g.op("Max", y, low), high)
    g.nodes.append(helper.make_node("Identity", [y], ["action"]))
    graph = helper.make_graph(g.nodes, "attitude_rl_policy", inputs,
                              [helper.make_tensor_value_info("action", TensorProto.DOUBLE, ["N", arrays.action_dim])],
                              initializer=g.inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="attitude_rl")
    onnx.checker.check_model(model)
    return model


def write_onnx(arrays: PolicyArrays, path: str | Path) -> Path:
    from attitude_rl.files import write_atomic

    return write_atomic(path, build_onnx(arrays).SerializeToString())  # onnx.save's bytes, never half a file
