"""Errors raised by :mod:`rbs_data`; all are ``ValueError`` subclasses so the CLI reports them in one line."""


class SweepError(ValueError):
    """A sweep definition is invalid; the message names the field, the value and what is allowed."""


class SchemaVersionError(ValueError):
    """A dataset was written with a schema version this reader does not understand."""


class DatasetMismatchError(ValueError):
    """An existing dataset directory belongs to another sweep, solver version or schema version."""
