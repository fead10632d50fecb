"""The list rule of every option that takes a comma-separated list, in the CLI and the UI alike."""

from __future__ import annotations

MAX_LIST = 64


def parse_list(text: str, name: str) -> list[str]:
    """Comma-separated names, none empty, no repeats, at most MAX_LIST: the CLI and the UI accept and refuse the
    same lists (ValueError naming the option or field)."""
    values = [v.strip() for v in str(text).split(",")]
    if not text or any(not v for v in values):
        raise ValueError(f"{name}: expects comma-separated names without empty entries, got {text!r}")
    if len(set(values)) != len(values):
        raise ValueError(f"{name}: {text!r} repeats a value")
    if len(values) > MAX_LIST:
        raise ValueError(f"{name}: at most {MAX_LIST} values, got {len(values)}")
    return values


def parse_int_list(text: str, name: str) -> list[int]:
    """Comma-separated integers by the same rule (empty entries, repeats and overlong lists refused as names are)."""
    values = parse_list(text, name)
    try:
        return [int(v) for v in values]
    except ValueError:
        raise ValueError(f"{name}: expects comma-separated integers, got {text!r}") from None
