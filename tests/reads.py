"""Test helper: a parameter dict that records which keys the code reads.

Used by the "every key the schema validates is read" tests of each stage: the
validated parameters are wrapped in :class:`Reads` where the stage loads them,
the stage runs, and the schema's keys minus the recorded ones are the dead inputs.
"""


class Reads(dict):
    """A dict that adds every key looked up (``[]``, ``get``) to ``seen``."""

    def __init__(self, *args, seen: set, **kw):
        super().__init__(*args, **kw)
        self.seen = seen

    def __getitem__(self, k):
        self.seen.add(k)
        return super().__getitem__(k)

    def get(self, k, default=None):
        self.seen.add(k)
        return super().get(k, default)

    def copy(self):
        return Reads(self, seen=self.seen)


def recording(load, seen: set):
    """Wrap the loader ``load`` so that what it returns records reads into ``seen``."""
    return lambda *a, **k: Reads(load(*a, **k), seen=seen)
