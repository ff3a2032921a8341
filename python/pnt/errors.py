# SPDX-License-Identifier: Apache-2.0
"""pnt status codes as Python exceptions.

Every failing C call raises a subclass of :class:`PntError` whose message is
the library's own pnt_last_error_message() for that call and whose
``status`` is the numeric pnt_status.
"""
from ._lib import lib


class PntError(Exception):
    """A pnt call failed; ``status`` holds the pnt_status value."""

    status = -1

    def __init__(self, message, status=None):
        super().__init__(message)
        if status is not None:
            self.status = status


class InvalidArgumentError(PntError, ValueError):
    status = 1


class OutOfMemoryError(PntError, MemoryError):
    status = 2


class TooLargeError(PntError, ValueError):
    status = 3


class PntIOError(PntError, OSError):
    status = 4


class CorruptDataError(PntError):
    status = 5


class UnsupportedVersionError(PntError):
    status = 6


class MismatchError(PntError, ValueError):
    status = 7


class OutOfRangeError(PntError, IndexError):
    status = 8


class CancelledError(PntError):
    status = 9


_BY_STATUS = {cls.status: cls for cls in (
    InvalidArgumentError, OutOfMemoryError, TooLargeError, PntIOError,
    CorruptDataError, UnsupportedVersionError, MismatchError,
    OutOfRangeError, CancelledError)}


def check(status):
    """Raises the exception for a non-zero pnt_status; returns None."""
    if status == 0:
        return
    message = lib.pnt_last_error_message().decode("utf-8", "replace")
    kind = lib.pnt_status_string(status).decode()
    cls = _BY_STATUS.get(status, PntError)
    raise cls("pnt: %s: %s" % (kind, message or "(no message)"), status)
