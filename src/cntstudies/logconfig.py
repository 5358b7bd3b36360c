"""Log records of the engines on the command line's stderr (``contactlaws --log INFO``)."""
from __future__ import annotations

import sys


def configure_logging(level: str) -> None:
    """The engines' log records (``shellfe``, ``cntatomistic``) at ``level`` on the current stderr."""
    import logging

    class _Stderr(logging.StreamHandler):
        stream = property(lambda self: sys.stderr, lambda self, value: None)

    for name in ("shellfe", "cntatomistic"):
        logger = logging.getLogger(name)
        logger.setLevel(getattr(logging, level))
        if not any(isinstance(h, _Stderr) or getattr(h, "_contactlaws_cli", False) for h in logger.handlers):
            h = _Stderr()
            h._contactlaws_cli = True
            h.setFormatter(logging.Formatter("%(name)s: %(message)s"))
            logger.addHandler(h)
