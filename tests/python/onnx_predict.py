"""Checks an ONNX model written by `graspx export` with the ONNX project's own checker and scores
a Parquet table with ONNX Runtime, the way a user would: each model input is the table column of
that name, as an [N, 1] array of the input's element type (float32, or float64). Prints JSON
(opsets, input names and types, output names, label, probabilities) for tests/export_onnx.rs to
compare with `graspx predict`.

Usage: python onnx_predict.py MODEL.onnx TABLE.parquet
"""

import json
import sys

import numpy as np
import onnx
import onnxruntime
import pyarrow.parquet as pq


def main(model_path, table_path):
    model = onnx.load(model_path)
    onnx.checker.check_model(model, full_check=True)
    session = onnxruntime.InferenceSession(model_path, providers=["CPUExecutionProvider"])
    table = pq.read_table(table_path)
    inputs = [i.name for i in session.get_inputs()]
    # Each input in the element type the model declares (float32, or float64).
    dtypes = {i.name: np.float64 if i.type == "tensor(double)" else np.float32
              for i in session.get_inputs()}
    feeds = {
        name: np.asarray(table.column(name), dtype=np.float64).astype(dtypes[name])[:, None]
        for name in inputs
    }
    label, probabilities = session.run(["label", "probabilities"], feeds)
    json.dump(
        {
            "ir_version": model.ir_version,
            "opsets": {o.domain or "ai.onnx": o.version for o in model.opset_import},
            "inputs": inputs,
            "input_types": [i.type for i in session.get_inputs()],
            "outputs": [o.name for o in session.get_outputs()],
            "metadata": {p.key: p.value for p in model.metadata_props},
            "label": label.tolist(),
            "probabilities": probabilities.astype(np.float64).tolist(),
        },
        sys.stdout,
    )


if __name__ == "__main__":
    main(*sys.argv[1:])
