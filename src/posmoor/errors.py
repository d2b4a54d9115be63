"""Errors shared by every layer (a leaf module: imports nothing of posmoor's)."""

from __future__ import annotations


class ScenarioError(ValueError):
    """Invalid scenario: ``problems`` holds one message per problem (field path, value, rule)."""

    def __init__(self, problems: list[str], source: str = "scenario"):
        self.problems = list(problems)
        self.source = source
        text = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{source}: {len(self.problems)} problem(s)\n{text}")
