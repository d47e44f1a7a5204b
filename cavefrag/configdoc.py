"""Write the key table of ``config/README.md`` from the schema: ``python -m cavefrag.configdoc``."""

from __future__ import annotations

import sys
from collections.abc import Iterator, Mapping
from typing import Any

from cavefrag.core.resources import REPO_ROOT
from cavefrag.core.schema import load_schema

README = REPO_ROOT / "config" / "README.md"
BEGIN, END = "<!-- keys:begin (python -m cavefrag.configdoc) -->", "<!-- keys:end -->"
HEADER = "| key | type | allowed | default | meaning (unit) |\n|---|---|---|---|---|"


def _resolve(sub: Mapping[str, Any], defs: Mapping[str, Any]) -> dict[str, Any]:
    if "$ref" in sub:
        return {**defs[sub["$ref"].rsplit("/", 1)[-1]], **{k: v for k, v in sub.items() if k != "$ref"}}
    return dict(sub)


def _allowed(sub: Mapping[str, Any], defs: Mapping[str, Any]) -> str:
    parts = []
    for key, sign in (
        ("exclusiveMinimum", ">"),
        ("minimum", "≥"),
        ("exclusiveMaximum", "<"),
        ("maximum", "≤"),
    ):
        if key in sub:
            parts.append(f"{sign} {sub[key]:g}")
    if "enum" in sub:
        parts.append(" \\| ".join(map(str, sub["enum"])))
    if "pattern" in sub:
        parts.append(f"`{sub['pattern']}`")
    if sub.get("type") == "array" and "items" in sub:
        inner = _allowed(_resolve(sub["items"], defs), defs)
        parts += [f"items {inner}"] if inner else []
    return ", ".join(parts)


def _rows(
    props: Mapping[str, Any], defs: Mapping[str, Any], required: list[str], prefix: str
) -> Iterator[str]:
    for key, raw in props.items():
        sub = _resolve(raw, defs)
        name, text = f"{prefix}{key}", " ".join(str(sub.get("description", "")).split())
        if sub.get("type") == "object" and "properties" in sub:
            yield f"| `{name}` | section | | {'required' if key in required else 'optional'} | {text} |"
            yield from _rows(sub["properties"], defs, sub.get("required", []), f"{name}.")
            continue
        default = sub.get("default", "required" if key in required else "—")
        default = f"{default:g}" if isinstance(default, float) else default
        kind = sub.get("type", "")
        kind = " or ".join(kind) if isinstance(kind, list) else kind
        yield f"| `{name}` | {kind} | {_allowed(sub, defs)} | {default} | {text} |"


def key_table() -> str:
    """The markdown table of every config key and of the device keys."""
    schema = load_schema()
    defs = schema["$defs"]
    device = defs["device"]
    return "\n".join(
        [
            HEADER,
            *_rows(schema["properties"], defs, schema["required"], ""),
            "",
            "### Device keys (`circuit.devices[k].<key>`)",
            "",
            HEADER,
            *_rows(device["properties"], defs, device["required"], ""),
        ]
    )


def main() -> None:
    text = README.read_text()
    head, _, rest = text.partition(BEGIN)
    _, _, tail = rest.partition(END)
    README.write_text(f"{head}{BEGIN}\n{key_table()}\n{END}{tail}")
    sys.stdout.write(f"wrote {README}\n")


if __name__ == "__main__":
    main()
