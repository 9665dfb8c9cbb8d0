"""Errors of the kinematics package; each is a :class:`twin.errors.TwinError`."""

from __future__ import annotations

from twin.errors import TwinError


class KinematicsError(TwinError):
    """Base class of the kinematics package's errors."""


class UnreachablePoseError(KinematicsError, ValueError):
    """A target pose that the arm cannot reach within tolerance."""
