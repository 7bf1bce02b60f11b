"""scikit-learn side of the forest benchmark (run by forest_vs_sklearn.rs).

Reads DATA_train_x.npy, DATA_train_y.npy, DATA_test_x.npy, DATA_test_y.npy written by the Rust
bench, fits RandomForestClassifier(n_estimators=20, max_features="sqrt") with each requested
n_jobs once (the Rust bench alternates calls with its own fits and keeps the fastest), and
prints one JSON object per n_jobs: threads, fit_s, fit_cpu_s (process CPU time of the fit, all
threads), predict_s, accuracy, auc.
Prints "SKIPPED: <reason>" if scikit-learn is not importable.
"""

import json
import sys
import time

try:
    import numpy as np
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.metrics import roc_auc_score
except ImportError as error:  # the Rust bench reports the sklearn rows as skipped
    print(f"SKIPPED: {error}")
    sys.exit(0)


def main():
    prefix, seed = sys.argv[1], int(sys.argv[2])
    threads = [int(t) for t in sys.argv[3].split(",")]
    train_x = np.load(prefix + "_train_x.npy")
    train_y = np.load(prefix + "_train_y.npy").astype(bool)
    test_x = np.load(prefix + "_test_x.npy")
    test_y = np.load(prefix + "_test_y.npy").astype(bool)
    for n_jobs in threads:
        forest = RandomForestClassifier(
            n_estimators=20, max_features="sqrt", n_jobs=n_jobs, random_state=seed
        )
        cpu, start = time.process_time(), time.perf_counter()
        forest.fit(train_x, train_y)
        fit_s = time.perf_counter() - start
        fit_cpu_s = time.process_time() - cpu
        start = time.perf_counter()
        proba = forest.predict_proba(test_x)[:, 1]
        predict_s = time.perf_counter() - start
        predicted = forest.classes_[np.argmax(forest.predict_proba(test_x), axis=1)]
        print(
            json.dumps(
                {
                    "threads": n_jobs,
                    "fit_s": fit_s,
                    "fit_cpu_s": fit_cpu_s,
                    "predict_s": predict_s,
                    "accuracy": float(np.mean(predicted == test_y)),
                    "auc": float(roc_auc_score(test_y, proba)),
                    "version": __import__("sklearn").__version__,
                }
            ),
            flush=True,
        )


if __name__ == "__main__":
    main()
