"""planexec.world: the world model (WM1-WM14, thesis 5.1.6) and guard rules I-V."""

from planexec.world.facts import Facts
from planexec.world.guards import RULES, GuardSubject, Violation, check_rule, check_rules
from planexec.world.journal import Change, JournalEntry
from planexec.world.model import Transaction, WorldModel
from planexec.world.state import (
    TABLE,
    InHand,
    ObjectState,
    Pose,
    SquareCorrection,
    WorldState,
    square_key,
)

__all__ = [
    "RULES",
    "TABLE",
    "Change",
    "Facts",
    "GuardSubject",
    "InHand",
    "JournalEntry",
    "ObjectState",
    "Pose",
    "SquareCorrection",
    "Transaction",
    "Violation",
    "WorldModel",
    "WorldState",
    "check_rule",
    "check_rules",
    "square_key",
]
