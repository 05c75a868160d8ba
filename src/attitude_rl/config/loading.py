"""Load scenario YAML files with errors that name the file, the key and the allowed values."""

from __future__ import annotations

import typing
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from attitude_rl.config.scenario import Scenario


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the file and the offending key."""

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = problems
        lines = "\n".join(f"  - {p}" for p in problems)
        super().__init__(f"invalid scenario {source}:\n{lines}")


def _submodel(model: type[BaseModel] | None, key: Any) -> type[BaseModel] | None:
    """The pydantic model held under ``key`` of ``model`` (through lists and optionals), if any."""
    if model is None or not isinstance(key, str) or key not in model.model_fields:
        return None
    stack = [model.model_fields[key].annotation]
    while stack:
        tp = stack.pop()
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            return tp
        stack.extend(typing.get_args(tp))
    return None


def _describe(err: dict, root: type[BaseModel]) -> str:
    # pydantic adds union-branch tags ('list[...]', 'constrained-float'); keep only real keys and indices
    loc = [p for p in err["loc"] if not (isinstance(p, str) and ("[" in p or "-" in p))]
    dotted = ".".join(str(p) for p in loc)
    kind = err["type"]
    if kind == "extra_forbidden":
        parent: type[BaseModel] | None = root
        for part in loc[:-1]:
            parent = _submodel(parent, part) if isinstance(part, str) else parent
        allowed = sorted(parent.model_fields) if parent is not None else []
        return f"{dotted}: unknown key; allowed keys here: {', '.join(allowed)}"
    if kind == "literal_error":
        expected = err.get("ctx", {}).get("expected", "")
        return f"{dotted}: got {err.get('input')!r}; allowed values: {expected}"
    if kind == "missing":
        return f"{dotted}: required key is missing"
    msg = err["msg"].removeprefix("Value error, ")
    text = f"{msg} (got {err.get('input')!r})" if kind != "value_error" else msg
    return f"{dotted}: {text}" if dotted else text


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    """Validate a mapping as a :class:`Scenario`; raise :class:`ScenarioError` naming ``source``."""
    if not isinstance(data, dict):
        raise ScenarioError(source, [f"the top level must be a mapping of keys, got {type(data).__name__}"])
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        problems, seen = [], set()
        for e in exc.errors():
            text = _describe(e, Scenario)
            key = text.split(":", 1)[0]
            if key not in seen:  # one message per key (a union reports each branch)
                seen.add(key)
                problems.append(text)
        raise ScenarioError(source, problems) from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(str(path), [f"cannot read file: {exc.strerror}"]) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(str(path), [f"not valid YAML: {exc}"]) from None
    return scenario_from_dict(data, source=str(path))
