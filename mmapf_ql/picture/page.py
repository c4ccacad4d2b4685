"""A self-contained HTML page (no network, no external assets): the frame every page of
mmapf-ql shares, around its own style and body."""

from __future__ import annotations

import html

_FRAME = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
  body {{ font-family: DejaVu Sans, Helvetica, Arial, sans-serif; background: #fafafa; }}
{style}</style>
</head>
<body>
{body}</body>
</html>
"""


def html_page(title: str, style: str, body: str) -> str:
    """``title`` is text (escaped here); ``style`` and ``body`` are markup."""
    return _FRAME.format(title=html.escape(title), style=style, body=body)
