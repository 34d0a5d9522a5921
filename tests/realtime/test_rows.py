"""GrowingRows: rows kept in order through every doubling, as a float array."""

import numpy as np
import pytest

from pathinvariant.realtime.rows import GrowingRows


def test_rows_survive_every_doubling():
    rows = GrowingRows(3, capacity=1)
    expected = [(k, 0.5 * k, -k) for k in range(1000)]
    for row in expected:
        rows.append(row)
    assert len(rows) == 1000
    np.testing.assert_array_equal(rows.array, np.array(expected, dtype=float))


def test_an_empty_table_has_its_width():
    assert GrowingRows(4).array.shape == (0, 4)


@pytest.mark.parametrize("width, capacity", [(0, 8), (2, 0)])
def test_bad_sizes(width, capacity):
    with pytest.raises(ValueError, match="expected both >= 1"):
        GrowingRows(width, capacity)
