"""Loading YAML specs into frozen pydantic models, with errors that name file, line and key.

Specs are parsed once: :func:`load_spec` reads the YAML (:mod:`skillchain.yamlio`: bounded, with
duplicate keys refused), remembers where every key and item stands, validates into a pydantic
model, and turns any failure into one :class:`SpecError` line such as
``skills/reach.yaml:12:5: sac.lerning_rate: unknown key (did you mean 'learning_rate'?)``.
"""

from __future__ import annotations

import difflib
import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, Self, TypeVar, get_args

from pydantic import BaseModel, ConfigDict, ValidationError, model_validator
from pydantic_core import ErrorDetails, InitErrorDetails, PydanticCustomError

from skillchain.errors import SpecError
from skillchain.yamlio import Loc, read_yaml

M = TypeVar("M", bound=BaseModel)


class _RangeMark:
    """Marks a ``(low, high)`` field (see :data:`Range`)."""


Range = Annotated[tuple[float, float], _RangeMark()]
"""A ``[low, high]`` pair of a spec: :class:`FrozenModel` checks ``low <= high``."""
_PAIRS = (("_low", "_high"), ("_min", "_max"))
"""Field-name suffixes of ranges kept in two fields (``size_low``/``size_high``, ``k_min``/``k_max``);
``low``/``high`` themselves pair too."""


def _ordered(low: Any, high: Any) -> bool:
    """``low <= high`` (elementwise for sequences); True where either is not a number."""
    lows, highs = (low, high) if isinstance(low, tuple | list) else ((low,), (high,))
    if not isinstance(highs, tuple | list) or len(lows) != len(highs):
        return True
    numbers = int | float
    pairs = [
        (a, b) for a, b in zip(lows, highs, strict=True) if isinstance(a, numbers) and isinstance(b, numbers)
    ]
    return all(a <= b for a, b in pairs)


def _is_range(metadata: list[Any], annotation: Any) -> bool:
    """Whether a field is a :data:`Range` (also inside ``Range | None``)."""
    if any(isinstance(m, _RangeMark) for m in metadata):
        return True
    return any(_is_range(list(getattr(a, "__metadata__", ())), a) for a in get_args(annotation))


class FrozenModel(BaseModel):
    """Base of every spec model: unknown keys are errors, parsed specs are immutable, numbers
    are finite (no ``.nan`` or ``.inf``), and every range is ordered: a :data:`Range` field, and
    a pair of fields named ``X_low``/``X_high``, ``X_min``/``X_max`` or ``low``/``high``. A new
    field gets these checks by its type or its name."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @model_validator(mode="after")
    def _ranges_ordered(self) -> Self:
        fields = type(self).model_fields
        for name, field in fields.items():
            value = getattr(self, name)
            if value is not None and _is_range(field.metadata, field.annotation) and not _ordered(*value):
                raise LocatedError((name,), f"low must be <= high, got [{value[0]}, {value[1]}]")
        names = [("low", "high")] + [
            (n, n[: -len(lo)] + hi) for n in fields for lo, hi in _PAIRS if n.endswith(lo)
        ]
        for low, high in names:
            if low in fields and high in fields:
                a, b = getattr(self, low), getattr(self, high)
                if a is not None and b is not None and not _ordered(a, b):
                    raise LocatedError((high,), f"{low} ({a}) must be <= {high} ({b})")
        return self


def location(path: Path, loc: Loc, marks: dict[Loc, tuple[int, int]]) -> str:
    """``file:line:col`` of the key at ``loc`` (or of its nearest parent that has a line)."""
    for n in range(len(loc), -1, -1):
        if loc[:n] in marks:
            line, col = marks[loc[:n]]
            return f"{path}:{line}:{col}"
    return str(path)


def _allowed_keys(model: type[BaseModel], loc: Loc) -> list[str]:
    """Field names of the sub-model reached by ``loc`` (best effort, for suggestions)."""
    current: Any = model
    for part in loc[:-1]:
        if isinstance(part, int) or not (isinstance(current, type) and issubclass(current, BaseModel)):
            continue
        field = current.model_fields.get(part)
        if field is None:
            return []
        current = field.annotation
    if isinstance(current, type) and issubclass(current, BaseModel):
        return list(current.model_fields)
    return []


def unknown_key_hint(key: str, allowed: list[str]) -> str:
    """``did you mean 'x'?`` for the allowed key closest to ``key``, else the allowed keys."""
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.5)
    return f"did you mean {close[0]!r}?" if close else f"allowed keys: {', '.join(allowed)}"


def format_validation_error(
    exc: ValidationError,
    path: Path,
    marks: dict[Loc, tuple[int, int]],
    model: type[BaseModel],
    prefix: Loc = (),
) -> str:
    """One line naming where the first error is, what is wrong, and how to fix it.

    Args:
        exc: The pydantic error.
        path: The file that was read.
        marks: Positions from :func:`read_yaml`.
        model: The model that was validated (for "did you mean" on unknown keys).
        prefix: Where in the file the validated data stands (for a sub-section).
    """
    err = exc.errors()[0]
    loc: Loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and p.startswith("function-")))
    problem = err.get("ctx", {}).get("error")
    if err["type"] == "value_error" and isinstance(problem, LocatedError):
        loc = (*loc, *problem.loc)  # the key a model validator named, relative to its model
    full = (*prefix, *loc)
    key = ".".join(str(p) for p in full) or "(top level)"
    if err["type"] == "value_error" and isinstance(problem, LocatedError):
        msg = problem.message
    elif err["type"] == "extra_forbidden":
        msg = f"unknown key ({unknown_key_hint(str(loc[-1]), _allowed_keys(model, loc))})"
    elif err["type"] == "missing":
        msg = "required key is missing"
    else:
        # A validator's message as written (pydantic's "Value error, " adds nothing).
        msg = str(problem) if err["type"] == "value_error" and problem is not None else err["msg"]
        shown = "input" in err and not isinstance(err["input"], dict | list)
        if shown and repr(err["input"]) not in msg:  # our validators often quote it already
            msg += f" (got {err['input']!r})"
    more = len(exc.errors()) - 1
    tail = f" [+{more} more error{'s' if more > 1 else ''}]" if more else ""
    return f"{location(path, full, marks)}: {key}: {msg}{tail}"


class LocatedError(ValueError):
    """A cross-field problem found by a model validator, and the key it is about (relative to
    the validated model), so that the message points at that key's line.

    Args:
        loc: Where the problem stands.
        message: What is wrong and how to fix it.
        cause: A nested model's own validation error (e.g. a skill's ``params`` validated by
            its parameter model): ``loc`` is then where that data stands, ``model`` its model.
        model: See ``cause``.
    """

    def __init__(
        self,
        loc: Loc,
        message: str,
        cause: ValidationError | None = None,
        model: type[BaseModel] | None = None,
    ) -> None:
        super().__init__(f"{'.'.join(str(p) for p in loc)}: {message}")
        self.loc = loc
        self.message = message
        self.cause = cause
        self.model = model


def plain(message: str) -> PydanticCustomError:
    """An error type whose message is ``message`` as written (no pydantic prefix)."""
    return PydanticCustomError("spec", "{message}", {"message": message})


def plain_details(err: ErrorDetails, loc: Loc) -> InitErrorDetails:
    """One pydantic error at ``loc``; a validator's ``value_error`` keeps only its own message
    (pydantic's "Value error, " adds nothing), and its input when the message does not quote it."""
    if err["type"] != "value_error":
        out: InitErrorDetails = {"type": err["type"], "loc": loc, "input": err["input"]}
        if "ctx" in err:
            out["ctx"] = err["ctx"]
        return out
    message = str(err.get("ctx", {}).get("error", err["msg"]))
    shown = err["input"] if repr(err["input"]) not in message else {}
    return {"type": plain(message), "loc": loc, "input": shown}


def located_problem(exc: ValidationError) -> LocatedError | None:
    """The :class:`LocatedError` a model validator raised first, if it did."""
    problem = exc.errors()[0].get("ctx", {}).get("error")
    return problem if isinstance(problem, LocatedError) else None


def describe_located(
    problem: LocatedError,
    path: Path,
    marks: dict[Loc, tuple[int, int]],
    model: type[BaseModel],
    at: Loc = (),
) -> str:
    """The one line of a :class:`LocatedError` raised by ``model``'s validator on the data at
    ``at`` of the file."""
    if problem.cause is not None and problem.model is not None:
        return format_validation_error(problem.cause, path, marks, problem.model, prefix=(*at, *problem.loc))
    details: list[InitErrorDetails] = [
        {"type": plain(problem.message), "loc": (*at, *problem.loc), "input": {}}
    ]
    return format_validation_error(
        ValidationError.from_exception_data(model.__name__, details), path, marks, model
    )


Describe = Callable[[ValidationError, Any, Path, dict[Loc, tuple[int, int]]], str]
"""Turns a failed validation of the data read from a file (with its marks) into one line."""


def load_spec(path: str | Path, model: type[M], describe: Describe | None = None) -> M:
    """Reads ``path`` and validates it as ``model``.

    Args:
        path: The YAML file.
        model: The pydantic model of its content.
        describe: How to word a validation error (default :func:`format_validation_error`).

    Raises:
        SpecError: On a missing file, YAML syntax error, or validation error, as one line.
    """
    path = Path(path)
    data, marks = read_yaml(path)
    if not isinstance(data, dict):
        raise SpecError(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        if describe is not None:
            raise SpecError(describe(exc, data, path, marks)) from None
        raise SpecError(format_validation_error(exc, path, marks, model)) from None


def spec_hash(model: BaseModel, exclude: set[str] | dict[str, Any] | None = None) -> str:
    """A stable short hash of a spec's non-default content (canonical JSON), for cards.

    Args:
        model: The spec.
        exclude: Fields to leave out, as pydantic's ``model_dump`` takes them (a set of
            top-level names, or a nested mapping).
    """
    data = model.model_dump(mode="json", exclude_defaults=True, exclude=exclude)
    blob = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]
