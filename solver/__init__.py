"""Fixpoints, realizability, synthesis, verification, patching, strategy formats."""

from .automaton import Node, Strategy
from .fixpoint import GoalIterates, Stats, WinningSet, pre, winning_set
from .realizability import Realizability, realizable
from .synth import SynthesisResult, Unrealizable, synthesize

__all__ = [
    "GoalIterates",
    "Node",
    "Realizability",
    "Stats",
    "Strategy",
    "SynthesisResult",
    "Unrealizable",
    "WinningSet",
    "pre",
    "realizable",
    "synthesize",
    "winning_set",
]
