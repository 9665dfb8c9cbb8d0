"""Every error class of twin/errors.py and of each package's errors.py derives from TwinError.

The modules are found on disk (every ``twin/**/errors.py``) and imported; their classes are
walked, so a new package's errors module or a new error class is covered without editing this.
"""

import importlib
import inspect
from pathlib import Path

import pytest

import twin
from twin.errors import TwinError

PACKAGE = Path(twin.__file__).resolve().parent


def _errors_modules() -> list[str]:
    names = []
    for path in sorted(PACKAGE.rglob("errors.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        names.append(".".join(parts))
    return names


ERRORS_MODULES = _errors_modules()


def _exception_classes(module) -> list[type]:
    return [obj for _, obj in inspect.getmembers(module, inspect.isclass)
            if issubclass(obj, BaseException)]


def test_the_errors_modules_are_found():
    assert "twin.errors" in ERRORS_MODULES
    assert {"twin.kinematics.errors", "twin.scenes.errors"} <= set(ERRORS_MODULES)


@pytest.mark.parametrize("module_name", ERRORS_MODULES)
def test_every_error_class_is_a_twin_error(module_name):
    module = importlib.import_module(module_name)
    classes = _exception_classes(module)
    assert classes, f"{module_name} defines no error"
    for cls in classes:
        assert issubclass(cls, TwinError), f"{module_name}.{cls.__name__} is not a TwinError"
        assert cls.__doc__, f"{module_name}.{cls.__name__} says not what it means"


def test_the_walk_would_see_a_stray_class():
    """The same walk reports a class that does not derive from TwinError (it can fail)."""
    import types

    fake = types.ModuleType("fake_errors")
    fake.Stray = type("Stray", (ValueError,), {})
    fake.Good = type("Good", (TwinError,), {})
    strays = [c for c in _exception_classes(fake) if not issubclass(c, TwinError)]
    assert strays == [fake.Stray]
