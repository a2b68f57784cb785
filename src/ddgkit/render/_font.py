"""Text on pictures, drawn with Pillow's anti-aliased TrueType font.

Pillow (a core dependency, see README "Dependencies") ships a scalable font
(``ImageFont.load_default(size)``), so labels are legible at any picture size
and every Unicode letter of a label has a glyph. The helpers here measure and
draw text on a :class:`PIL.ImageDraw.ImageDraw`; the renderer and the panels
decide where.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from PIL import ImageDraw, ImageFont

__all__: list[str] = []  # private helpers of the render package


@lru_cache(maxsize=32)
def font(size: int) -> Any:
    """The default TrueType font at ``size`` pixels (cached)."""
    return ImageFont.load_default(size=max(6, int(size)))


def text_width(text: str, size: int) -> int:
    """Width in pixels of ``text`` at ``size``."""
    if not text:
        return 0
    return int(round(font(size).getlength(text)))


def line_height(size: int) -> int:
    """Distance in pixels between two lines of text at ``size``."""
    return int(round(size * 1.25))


def draw_text(draw: ImageDraw.ImageDraw, text: str, x: float, y: float, size: int,
              ink: tuple[int, ...], anchor: str = "la") -> None:
    """Draw ``text`` with its anchor (Pillow's two-letter code, default left-ascender) at (x, y)."""
    draw.text((x, y), text, fill=ink, font=font(size), anchor=anchor)


def fit_text(text: str, size: int, width: int) -> str:
    """``text``, shortened with an ellipsis if it is wider than ``width`` pixels."""
    if text_width(text, size) <= width:
        return text
    while len(text) > 1 and text_width(text + "\u2026", size) > width:
        text = text[:-1]
    return text + "\u2026"


def wrap_text(text: str, size: int, width: int) -> list[str]:
    """``text`` broken into lines at spaces, each at most ``width`` pixels wide if possible."""
    lines: list[str] = []
    for word in text.split():
        if lines and text_width(lines[-1] + " " + word, size) <= width:
            lines[-1] += " " + word
        else:
            lines.append(word)
    return [fit_text(ln, size, width) for ln in lines]
