"""The model finder reads a streamed file a bounded number of times (issue 34).

The bound docs/lightfield_model.md states ("Growth to 1e8 rays, streamed"): every ray of
the file is read at most :data:`READS_PER_RAY` times — the opening's NaN/inf scan
(:class:`~paraxial.lightfield.stream.ChunkedSource`), the plan's 250 k-ray pilot, the
angle bins' pilot and the one histogram pass — and the finder iterates the chunks once.
Where a read decodes a storage unit whole (zarr), the bound holds per unit. The reads are
counted at the file (every ``Column.read`` of ``ray_x``) and at the source
(:class:`~paraxial.lightfield.source.CountingSource`); a finder that made a second
histogram pass is caught (the last test).
"""

from __future__ import annotations

import numpy as np
import pytest
from _read_log import record_reads

from paraxial.lightfield import synthesize
from paraxial.lightfield.model import find as model_find
from paraxial.lightfield.model import find_pictures_model
from paraxial.lightfield.refocus import CHUNK_RAYS
from paraxial.lightfield.source import CountingSource
from paraxial.lightfield.stream import ChunkedSource
from paraxial.lightfield.stream_write import write_hdf5, write_zarr

#: More rays than twice the 250 k-ray pilot, so the pilots are read as blocks, not as the
#: whole file (ChunkedSource.spread).
N = 1_200_000
#: The stated bound: the opening scan, two pilots, the histogram.
READS_PER_RAY = 4
PILOT = 250_000
#: zarr chunk (rays): 12 units, each holding several of a pilot's 64 blocks.
ZARR_UNIT = 100_000


def _pieces(b, k=300_000):
    for i in range(0, len(b), k):
        yield b[i:i + k]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    g = np.random.default_rng(4)
    pics = [g.random((48, 48, 3)) for _ in range(2)]    # colour varies: zarr stores it
    rays = synthesize(pics, [-0.01, 0.02], n_rays=N, rng=4, widths=0.01, max_angle=0.08,
                      law="uniform").lightfield.rays
    d = tmp_path_factory.mktemp("passes")
    return {"hdf5": write_hdf5(d / "lf.mat", _pieces(rays), N, color=True),
            "zarr": write_zarr(d / "lf.zarr", _pieces(rays), N, color=True,
                               zarr_chunk=ZARR_UNIT)}


def _run_counted(path, monkeypatch):
    """Open ``path`` streamed and run the model finder, every read of ``ray_x`` recorded."""
    reads = record_reads(monkeypatch)
    inner = ChunkedSource(path)
    src = CountingSource(inner)
    result = find_pictures_model(src)
    return inner, src, result, reads


def _check_reads(inner, src, reads):
    """The stated bound, on reads recorded by :func:`_run_counted` (AssertionError if not)."""
    unit = inner.storage_unit or 1
    cover = np.zeros(-(-inner.n_raw // unit) + 1, dtype=np.int64)
    for s, e in reads:                        # each read costs the units it touches
        cover[s // unit] += 1
        cover[-(-e // unit)] -= 1
    assert np.cumsum(cover).max() <= READS_PER_RAY
    assert src.passes == 1 and src.full_passes == 1.0
    assert src.spread_calls <= 2 and src.spread_rays <= 2 * PILOT
    if not inner.storage_unit:                # reads cost only their rays
        assert inner.rays_read_from_file <= 2 * inner.n_raw + 2 * (PILOT + 64)


@pytest.mark.parametrize("fmt", ["hdf5", "zarr"])
def test_streamed_finder_reads_each_ray_at_most_four_times(files, fmt, monkeypatch):
    inner, src, result, reads = _run_counted(files[fmt], monkeypatch)
    _check_reads(inner, src, reads)
    assert result.passes == 1
    assert sum(e - s for s, e in reads) == inner.rays_read_from_file
    assert sorted(round(la.distance, 3) for la in result.layers) == [-0.01, 0.02]


def test_a_second_histogram_pass_breaks_the_bound(files, monkeypatch):
    build = model_find.build_histogram

    def twice(*args, **kwargs):
        build(*args, **kwargs)
        return build(*args, **kwargs)

    monkeypatch.setattr(model_find, "build_histogram", twice)
    inner, src, _, reads = _run_counted(files["hdf5"], monkeypatch)
    with pytest.raises(AssertionError):
        _check_reads(inner, src, reads)


def test_counting_source_counts_and_changes_nothing(files):
    inner = ChunkedSource(files["hdf5"])
    src = CountingSource(inner)
    assert len(src) == len(inner) == N and src.has_color
    img = src.refocus(0.02, 0.012, 32, color=False)
    np.testing.assert_array_equal(img, inner.refocus(0.02, 0.012, 32, color=False))
    assert (src.passes, src.full_passes) == (1, 1.0)
    assert src.chunks_read == -(-N // CHUNK_RAYS)           # re-buffered refocus chunks
    sub = src.spread(1000)
    assert (src.spread_calls, src.spread_rays) == (1, len(sub))
    with pytest.raises(TypeError, match="inner must be a RaySource, got str"):
        CountingSource("lf.mat")
