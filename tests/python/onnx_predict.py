"""Checks an ONNX model written by `graspx export` with the ONNX project's own checker and scores
a Parquet table with ONNX Runtime, the way a user would: the model's one input is an [N, F] array
of the input's element type (float32, or float64) whose columns are the table's columns named,
in order, by the metadata property `graspx.columns` (a JSON array). Prints JSON (opsets, input
names, types and shapes, output names, metadata, label, probabilities) for
tests/export_onnx.rs to compare with `graspx predict`.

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
    metadata = session.get_modelmeta().custom_metadata_map
    columns = json.loads(metadata["graspx.columns"])
    table = pq.read_table(table_path)
    (features,) = session.get_inputs()
    dtype = np.float64 if features.type == "tensor(double)" else np.float32
    matrix = np.column_stack(
        [np.asarray(table.column(name), dtype=np.float64) for name in columns]
    ).astype(dtype)
    label, probabilities = session.run(["label", "probabilities"], {features.name: matrix})
    json.dump(
        {
            "ir_version": model.ir_version,
            "opsets": {o.domain or "ai.onnx": o.version for o in model.opset_import},
            "inputs": [i.name for i in session.get_inputs()],
            "input_types": [i.type for i in session.get_inputs()],
            "input_shapes": [list(i.shape) for i in session.get_inputs()],
            "outputs": [o.name for o in session.get_outputs()],
            "metadata": {p.key: p.value for p in model.metadata_props},
            "label": label.tolist(),
            "probabilities": probabilities.astype(np.float64).tolist(),
        },
        sys.stdout,
    )


if __name__ == "__main__":
    main(*sys.argv[1:])
