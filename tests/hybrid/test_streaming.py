"""simulate(..., sink=): the samples a sink receives, a chunk at a time, are the solution an
in-memory run returns, sample for sample (the in-memory run is the oracle)."""

import numpy as np
import pytest
from hybrid_models import BouncingBall, Overlap

from pathinvariant.hybrid import HybridSystem, Priority, simulate


class Collector:
    """A sink that keeps copies of what it is given, and the largest chunk."""

    def __init__(self):
        self.parts = []
        self.largest = 0

    def write(self, t, j, x, u):
        self.parts.append((t.copy(), j.copy(), x.copy(), None if u is None else u.copy()))
        self.largest = max(self.largest, len(t))

    def arrays(self):
        t, j, x, u = zip(*self.parts, strict=True)
        inputs = None if all(v is None for v in u) else np.concatenate(u)
        return np.concatenate(t), np.concatenate(j), np.concatenate(x), inputs


class HeldDecay(HybridSystem):
    """x' = u with u = -x sampled and held, reset to 1 at x <= 0.2 (inputs recorded)."""

    def feedback(self, t, x):
        return -x

    def flow_map_with_input(self, t, x, u):
        return u

    def in_flow_set(self, t, x):
        return x[0] >= 0.2

    def in_jump_set(self, t, x):
        return x[0] <= 0.2

    def jump_map(self, t, x):
        return np.ones(1)

    def jump_guards(self, t, x):
        return 0.2 - x


CASES = {
    "ball adaptive": (BouncingBall(), [1.0, 0.0], (0.0, 5.0), {"output_dt": 0.01}),
    "ball every step": (BouncingBall(), [1.0, 0.0], (0.0, 3.0), {}),
    "ball fixed": (BouncingBall(), [1.0, 0.0], (0.0, 4.0),
                   {"integrator": "fixed", "dt": 0.01, "output_dt": 0.02}),
    "held input": (HeldDecay(), [1.0], (0.0, 6.0),
                   {"integrator": "fixed", "dt": 0.01, "control_period": 0.05}),
    # a flow that is impossible from the start is forgotten (the simulator's truncate)
    "impossible flow": (Overlap(), [1.0], (0.0, 3.5), {"priority": Priority.FLOW}),
}


@pytest.mark.parametrize("chunk_rows", [2, 3, 17])
@pytest.mark.parametrize("case", list(CASES))
def test_the_streamed_samples_are_the_in_memory_solution(case, chunk_rows):
    system, x0, span, options = CASES[case]
    whole = simulate(system, x0, span, **options)
    sink = Collector()
    last = simulate(system, x0, span, sink=sink, chunk_rows=chunk_rows, **options)
    t, j, x, u = sink.arrays()
    np.testing.assert_array_equal(t, whole.t)
    np.testing.assert_array_equal(j, whole.j)
    np.testing.assert_array_equal(x, whole.x)
    if options.get("integrator") == "fixed" and system.feedback is not None:
        np.testing.assert_array_equal(u, whole.u)
    # the returned solution holds the last sample; the jumps count the whole arc
    assert len(last.t) == 1 and last.t[0] == whole.t[-1]
    np.testing.assert_array_equal(last.x[0], whole.x[-1])
    np.testing.assert_array_equal(last.jump_indices, whole.jump_indices)
    np.testing.assert_array_equal(last.flow_lengths, whole.flow_lengths)
    assert last.termination_cause is whole.termination_cause
    assert sink.largest <= chunk_rows  # the memory of the run: one chunk


def test_a_chunk_below_two_samples_is_refused():
    with pytest.raises(ValueError, match=r"chunk_rows = 1: expected an integer >= 2"):
        simulate(BouncingBall(), [1.0, 0.0], (0.0, 1.0), sink=Collector(), chunk_rows=1)
