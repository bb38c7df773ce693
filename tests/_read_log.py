"""Record which rays a streamed source reads: every ``Column.read`` of one column."""

from __future__ import annotations

from paraxial.lightfield import chunked


def record_reads(monkeypatch, name: str = "ray_x") -> list[tuple[int, int]]:
    """Patch :meth:`paraxial.lightfield.chunked.Column.read` (for the test) to append each
    ``(start, stop)`` read of column ``name`` to the returned list."""
    reads: list[tuple[int, int]] = []
    original = chunked.Column.read

    def read(self, start, stop):
        if self.name == name:
            reads.append((start, stop))
        return original(self, start, stop)

    monkeypatch.setattr(chunked.Column, "read", read)
    return reads
