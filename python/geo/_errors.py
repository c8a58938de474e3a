"""geo.Error and its subclasses, one per geo_status code (geo/core.h).

Each carries the library's message as geo_last_error() gave it on the
calling thread ("bunny.obj:1234: face index 90210 out of range (35947
vertices)") and the status name ("invalid-data"). The subclasses also derive
from the built-in exception a Python caller would expect: ValueError for bad
arguments and data, OSError for I/O, MemoryError, NotImplementedError for
what the build lacks.
"""
from ._lib import lib


class Error(Exception):
    """A libgeo failure: `status` is the geo_status code, `message` the library's text."""
    status = None
    status_name = "error"

    def __init__(self, message):
        super().__init__(message)
        self.message = message

    def __str__(self):
        return self.message


class InvalidArgumentError(Error, ValueError):
    """GEO_ERR_INVALID_ARGUMENT: a parameter out of its documented range."""
    status = 1
    status_name = "invalid-argument"


class InvalidDataError(Error, ValueError):
    """GEO_ERR_INVALID_DATA: malformed or inconsistent input data (parse errors, NaN, bad indices)."""
    status = 2
    status_name = "invalid-data"


class IOError(Error, OSError):  # noqa: A001 - geo.IOError, distinct from the builtin, also an OSError
    """GEO_ERR_IO: open / read / write / rename failed."""
    status = 3
    status_name = "io"

    def __init__(self, message):
        Error.__init__(self, message)

    def __str__(self):
        return self.message


class OutOfMemoryError(Error, MemoryError):
    """GEO_ERR_OUT_OF_MEMORY: an allocation failed."""
    status = 4
    status_name = "out-of-memory"


class LimitError(Error):
    """GEO_ERR_LIMIT: the input or the request would exceed a size or memory limit."""
    status = 5
    status_name = "limit"


class UnsupportedError(Error, NotImplementedError):
    """GEO_ERR_UNSUPPORTED: a format, feature or backend not available in this build."""
    status = 6
    status_name = "unsupported"


_BY_STATUS = {cls.status: cls for cls in
              (InvalidArgumentError, InvalidDataError, IOError, OutOfMemoryError, LimitError, UnsupportedError)}


def error_for(status, message=None):
    """The exception for a geo_status, with the calling thread's last message."""
    if message is None:
        message = lib.geo_last_error().decode("utf-8", "replace")
    cls = _BY_STATUS.get(status, Error)
    e = cls(message)
    if cls is Error:
        e.status = status
    return e


def check(status):
    """Raises the matching geo.Error unless status is GEO_OK."""
    if status:
        raise error_for(status)


def invalid_argument(message):
    return InvalidArgumentError(message)
