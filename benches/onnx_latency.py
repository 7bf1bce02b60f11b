"""ONNX Runtime's side of benches/onnx_latency.rs: scores every row of a Parquet table one row
at a time (one [1, 1] array per model input, named by the table's columns, of the input's
declared element type: float64 or float32) and prints
the fastest pass's microseconds per row.

Usage: python onnx_latency.py MODEL.onnx TABLE.parquet PASSES
"""

import sys
import time

import numpy as np
import onnxruntime
import pyarrow.parquet as pq


def main(model_path, table_path, passes):
    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = 1
    session = onnxruntime.InferenceSession(
        model_path, options, providers=["CPUExecutionProvider"]
    )
    names = [i.name for i in session.get_inputs()]
    dtypes = [np.float64 if i.type == "tensor(double)" else np.float32 for i in session.get_inputs()]
    table = pq.read_table(table_path)
    columns = [
        np.asarray(table.column(n), dtype=np.float64).astype(t) for n, t in zip(names, dtypes)
    ]
    rows = [
        {n: c[r : r + 1, None] for n, c in zip(names, columns)} for r in range(len(columns[0]))
    ]
    repeat = -(-20_000 // len(rows))
    outputs = ["probabilities"]

    def one_pass():
        for _ in range(repeat):
            for feed in rows:
                session.run(outputs, feed)

    one_pass()  # warm-up
    best = float("inf")
    for _ in range(int(passes)):
        start = time.perf_counter()
        one_pass()
        best = min(best, time.perf_counter() - start)
    print(best / (repeat * len(rows)) * 1e6)


if __name__ == "__main__":
    main(*sys.argv[1:])
