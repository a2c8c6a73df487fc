"""AST -> symbolic game (BDDs via dd): ``compile_spec`` and ``Game``."""

from .bdd import BACKENDS, and_exists, backend_name, default_backend, new_manager
from .game import Game, VarBits, compile_spec, conjoin, reach_game

__all__ = [
    "BACKENDS",
    "Game",
    "VarBits",
    "and_exists",
    "backend_name",
    "compile_spec",
    "conjoin",
    "default_backend",
    "new_manager",
    "reach_game",
]
