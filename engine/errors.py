"""Errors the engine raises for bad input.  Each carries one line fit for a user."""


class AesetError(ValueError):
    """Bad input: the message is one line that names what is wrong."""


class AircraftDataError(AesetError):
    """An aircraft data file is malformed; the message names the file and the field."""


class SpecError(AesetError):
    """A trim, section or line specification is malformed."""
