"""Load scenario YAML files with errors that name the file, the key and the allowed values."""

from __future__ import annotations

import decimal
import math
import re
import stat
import typing
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from attitude_rl.config.scenario import Scenario


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the file and the offending key."""

    def __init__(self, source: str, problems: list[str], what: str = "scenario"):
        self.source = source
        self.problems = problems
        lines = "\n".join(f"  - {p}" for p in problems)
        super().__init__(f"invalid {what} {source}:\n{lines}")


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


def _short(value: Any, limit: int = 80) -> str:
    """``repr(value)``, cut to ``limit`` characters (a message should not echo a list of thousands of entries)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text):,} characters)"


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
        return f"{dotted}: got {_short(err.get('input'))}; allowed values: {expected}"
    if kind == "missing":
        return f"{dotted}: required key is missing"
    msg = err["msg"].removeprefix("Value error, ")
    text = f"{msg} (got {_short(err.get('input'))})" if kind != "value_error" else msg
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


MAX_FILE_BYTES = 1_000_000  # a scenario or training config is a few kB


class StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses what would be silently reinterpreted or blow up: a key given twice in
    one mapping (PyYAML keeps the last), anchors and aliases (a few lines of nested aliases expand to billions
    of nodes for the validator)."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.MarkedYAMLError("while reading the file", None, "aliases (*name) are not allowed here",
                                       event.start_mark)
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                raise yaml.MarkedYAMLError("while reading a mapping", node.start_mark, "a key must be a plain "
                                           "value", key_node.start_mark) from None
            if key in seen:
                raise yaml.MarkedYAMLError("while reading a mapping", node.start_mark,
                                           f"key {key!r} is given twice (line {seen[key] + 1} and line "
                                           f"{key_node.start_mark.line + 1}); give each key once",
                                           key_node.start_mark)
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


# YAML 1.2 floats: PyYAML follows YAML 1.1, where a float needs a dot, so ``learning_rate: 3e-4`` or ``steps: 1e5``
# would be read as text; read them as the numbers they are (ints keep their own resolver, which is checked first).
# Written without a dot and whole (``steps: 2e4``, ``buffer_size: 1e6``), the number is the count it writes, an int;
# with a dot (``wheel: 1.0``) it is a real number, which a whole-number key refuses (config/base.py).
_EXPONENT_TAG = "tag:attitude_rl,2026:exponent-number"
StrictLoader.add_implicit_resolver(
    _EXPONENT_TAG,
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def _exponent_number(loader, node):
    text = loader.construct_scalar(node)
    x = float(text.replace("_", ""))
    if "." not in text and math.isfinite(x) and x.is_integer() and abs(x) <= 2**63:
        return int(decimal.Decimal(text.replace("_", "")))
    return x


StrictLoader.add_constructor(_EXPONENT_TAG, _exponent_number)


def read_yaml(path: str | Path, what: str = "scenario"):
    """The data of a YAML file, or :class:`ScenarioError` naming the file: unreadable, too large, not UTF-8
    text, not valid YAML, duplicate keys, aliases."""
    path = Path(path)
    try:
        st = path.stat()
        if stat.S_ISDIR(st.st_mode):
            raise ScenarioError(str(path), ["cannot read file: Is a directory"], what)
        if not stat.S_ISREG(st.st_mode):  # a FIFO would block, /dev/zero never end
            raise ScenarioError(str(path), [f"not a regular file; a {what} file is YAML text"], what)
        size = st.st_size
        if size > MAX_FILE_BYTES:
            raise ScenarioError(str(path), [f"{size} bytes; a {what} file is at most {MAX_FILE_BYTES} bytes"], what)
        with path.open("rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)  # bounded, should the file grow while it is read
        if len(data) > MAX_FILE_BYTES:
            raise ScenarioError(str(path), [f"over {MAX_FILE_BYTES} bytes; a {what} file is at most that"], what)
        text = data.decode("utf-8")
    except OSError as exc:
        raise ScenarioError(str(path), [f"cannot read file: {exc.strerror}"], what) from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(str(path), [f"not a text file (invalid UTF-8 at byte {exc.start}); a {what} file is "
                                        "YAML text"], what) from None
    try:
        return yaml.load(text, Loader=StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        raise ScenarioError(str(path), [f"not valid YAML: {exc}"], what) from None
    except RecursionError:
        raise ScenarioError(str(path), ["not valid YAML: nested too deeply"], what) from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file."""
    return scenario_from_dict(read_yaml(path), source=str(Path(path)))


def resolve_scenario(scenario: Scenario | str | Path | dict | None, env: dict | None = None) -> Scenario:
    """A :class:`Scenario` from an object, a YAML path or a dict, with ``env`` keys merged into its env section."""
    if scenario is None:
        from attitude_rl.resources import PAPER_SCENARIO

        scenario = PAPER_SCENARIO
    if isinstance(scenario, str | Path):
        scenario = load_scenario(scenario)
    elif isinstance(scenario, dict):
        scenario = scenario_from_dict(scenario)
    if env:
        data = scenario.model_dump()
        for key, value in env.items():
            if isinstance(value, dict) and isinstance(data["env"].get(key), dict):
                data["env"][key].update(value)
            else:
                data["env"][key] = value
        scenario = scenario_from_dict(data, source=f"{scenario.name} + env overrides")
    return scenario
