"""A few helpers over ElementTree, so every picture is well-formed SVG by construction."""

from __future__ import annotations

import xml.etree.ElementTree as ET

NS = "http://www.w3.org/2000/svg"


def _value(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.1f}".rstrip("0").rstrip(".")
    return str(value)


def add(parent: ET.Element, tag: str, text: str | None = None, /, **attrs: object) -> ET.Element:
    """A child element; ``class_`` and ``font_size`` style names become ``class``, ``font-size``
    (the text is positional: an attribute can never fill it)."""
    element = ET.SubElement(
        parent, tag, {k.rstrip("_").replace("_", "-"): _value(v) for k, v in attrs.items() if v is not None}
    )
    if text is not None:
        element.text = text
    return element


def document(width: float, height: float) -> ET.Element:
    return ET.Element(
        "svg",
        {
            "xmlns": NS,
            "width": _value(width),
            "height": _value(height),
            "viewBox": f"0 0 {_value(width)} {_value(height)}",
            "font-family": "DejaVu Sans, Helvetica, Arial, sans-serif",
        },
    )


def to_string(root: ET.Element) -> str:
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=False) + "\n"


def points(pts) -> str:
    return " ".join(f"{_value(float(x))},{_value(float(y))}" for x, y in pts)
