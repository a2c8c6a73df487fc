"""Spec families and bundled examples.

- :mod:`gr1patch.specs.gridworld`: random gridworlds with a dynamic obstacle
  (the patching paper's Section IV-A) and the "new static obstacle" change.
- :mod:`gr1patch.specs.families`: ``arbiter(n)`` and ``lift(n)`` of
  Piterman, Pnueli and Sa'ar (2006).
- ``examples/``: bundled ``.spc``/``.edc`` files (:func:`example_path`).
"""

from __future__ import annotations

from importlib.resources import files

from . import families, gridworld
from .families import arbiter, lift
from .gridworld import (
    World,
    block,
    block_candidates,
    edc_text,
    neighbourhood,
    parse_world,
    plausible,
    world_spec,
)

# The generator is ``gridworld.gridworld(rows, cols, density, seed)``: the
# name ``gridworld`` here is the module, so that
# ``from gr1patch.specs.gridworld import ...`` keeps working.


def example_path(name: str):
    """A bundled example file (a Traversable; ``str()`` of it is a path when installed on disk)."""
    return files(__package__).joinpath("examples", name)


__all__ = [
    "World",
    "arbiter",
    "block",
    "block_candidates",
    "edc_text",
    "example_path",
    "families",
    "gridworld",
    "lift",
    "neighbourhood",
    "parse_world",
    "plausible",
    "world_spec",
]
