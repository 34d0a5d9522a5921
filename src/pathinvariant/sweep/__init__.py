"""Many runs of Algorithm 1: Theorem 1's claims measured over starts.

- :mod:`~pathinvariant.sweep.sampling`: the samples (start, seed, settings) of a sweep;
- :mod:`~pathinvariant.sweep.outcome`: each run's claims of Theorem 1 and Lemma 1, their
  robustness margins and the class of its outcome;
- :mod:`~pathinvariant.sweep.worker`: one sample -> one row (one :func:`pathinvariant.run`);
- :mod:`~pathinvariant.sweep.engine`: the Dask distributed engine that runs batches;
- :mod:`~pathinvariant.sweep.store`: the Parquet dataset, written in chunks, resumable;
- :mod:`~pathinvariant.sweep.sweep`: :func:`run_sweep`, the whole sweep;
- :mod:`~pathinvariant.sweep.report`: rates with Wilson intervals, figures, replays;
- :mod:`~pathinvariant.sweep.falsify`: the search for the starts closest to a failure.

Needs the ``sweep`` extra (dask[distributed], pyarrow).
"""

from __future__ import annotations

__all__ = ["Sample", "sample_starts", "grid_starts", "read_starts_csv", "run_sweep",
           "read_results", "write_report", "falsify", "CLAIMS", "OUTCOMES"]

_EXPORTS = {
    "Sample": "sampling", "sample_starts": "sampling", "grid_starts": "sampling",
    "read_starts_csv": "sampling", "run_sweep": "sweep", "read_results": "store",
    "write_report": "report", "falsify": "falsify", "CLAIMS": "outcome",
    "OUTCOMES": "outcome",
}


def __getattr__(name):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f"pathinvariant.sweep.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module 'pathinvariant.sweep' has no attribute {name!r}")
