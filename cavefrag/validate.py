"""Check mine config files from the command line: ``python -m cavefrag.validate FILE [OVERLAY …]``.

Prints the validated mine name, or the one-line error naming the key and value, and exits 1. The
Makefile runs it before Snakemake, whose own YAML reader would show a traceback for a file that is
not UTF-8 (it reads ``--configfile`` before the workflow's validation can run).
"""

from __future__ import annotations

import sys

from cavefrag.config import ConfigError, load_config


def main(argv: list[str] | None = None) -> int:
    paths = sys.argv[1:] if argv is None else argv
    if not paths:
        print("usage: python -m cavefrag.validate config/config.yaml [overlay.yaml …]", file=sys.stderr)
        return 2
    try:
        cfg = load_config(*paths)
    except ConfigError as exc:
        print(f"config error: {exc}", file=sys.stderr)
        return 1
    print(f"config ok: mine {cfg['mine']['name']!r} from {' + '.join(paths)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
