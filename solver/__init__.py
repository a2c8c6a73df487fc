"""Fixpoints, realizability, synthesis, verification, patching, strategy formats."""

from .automaton import Node, Strategy
from .fixpoint import GoalIterates, Stats, WinningSet, pre, winning_set
from .realizability import Realizability, realizable
from .synth import DEFAULT_MAX_NODES, StrategyTooLarge, SynthesisResult, Unrealizable, synthesize

__all__ = [
    "DEFAULT_MAX_NODES",
    "GoalIterates",
    "Node",
    "Realizability",
    "Stats",
    "Strategy",
    "StrategyTooLarge",
    "SynthesisResult",
    "Unrealizable",
    "WinningSet",
    "pre",
    "realizable",
    "synthesize",
    "winning_set",
]
