"""ONNX Runtime's side of benches/onnx_latency.rs: scores the rows of a Parquet table with an
export's one [N, F] input (columns in the order of the metadata `graspx.columns`, in the input's
declared element type: float64 or float32), once one row per call ([1, F]) and once 1000 rows
per call ([1000, F], the table's rows repeated in order), and prints the fastest pass's
microseconds per row and per 1000-row batch.

Usage: python onnx_latency.py MODEL.onnx TABLE.parquet PASSES
"""

import json
import sys
import time

import numpy as np
import onnxruntime
import pyarrow.parquet as pq

BATCH = 1000


def fastest(passes, one_pass):
    one_pass()  # warm-up
    best = float("inf")
    for _ in range(passes):
        start = time.perf_counter()
        one_pass()
        best = min(best, time.perf_counter() - start)
    return best


def main(model_path, table_path, passes):
    passes = int(passes)
    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = 1
    session = onnxruntime.InferenceSession(
        model_path, options, providers=["CPUExecutionProvider"]
    )
    columns = json.loads(session.get_modelmeta().custom_metadata_map["graspx.columns"])
    (features,) = session.get_inputs()
    dtype = np.float64 if features.type == "tensor(double)" else np.float32
    table = pq.read_table(table_path)
    matrix = np.column_stack(
        [np.asarray(table.column(n), dtype=np.float64) for n in columns]
    ).astype(dtype)
    rows = [np.ascontiguousarray(matrix[r : r + 1]) for r in range(len(matrix))]
    batch = np.ascontiguousarray(matrix[np.arange(BATCH) % len(matrix)])
    outputs = ["probabilities"]
    repeat = -(-20_000 // len(rows))

    def row_pass():
        for _ in range(repeat):
            for row in rows:
                session.run(outputs, {features.name: row})

    batches = 20

    def batch_pass():
        for _ in range(batches):
            session.run(outputs, {features.name: batch})

    per_row = fastest(passes, row_pass) / (repeat * len(rows)) * 1e6
    per_batch = fastest(passes, batch_pass) / batches * 1e6
    print(per_row, per_batch)


if __name__ == "__main__":
    main(*sys.argv[1:])
