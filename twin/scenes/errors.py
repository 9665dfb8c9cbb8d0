"""Errors of the scenes package; each is a :class:`twin.errors.TwinError`."""

from __future__ import annotations

from twin.errors import TwinError

__all__ = ["SceneError", "ImageSizeError", "UsdError"]


class SceneError(TwinError):
    """Base class of the scenes package's errors."""


class ImageSizeError(SceneError, ValueError):
    """An image size the renderer cannot draw (not positive, or above the GL driver's limit);
    the message names the limit."""


class UsdError(SceneError, ValueError):
    """A USD output that cannot be written as asked (a file name whose suffix is not a USD
    layer's or package's, or no output named at all); the message names the option."""
