"""The error raised for input a user must fix (a file, a field, a value)."""


class InputError(ValueError):
    """Bad input: names where it is (``source``, ``field``) and what is wrong.

    Parameters
    ----------
    message : str
        What is wrong and, where possible, what would be right.
    source : str, optional
        The file (or other origin) the input came from.
    field : str, optional
        The JSON path of the offending value, for example ``rectangles[3].width``.
    """

    def __init__(self, message: str, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        self.reason = message
        where = ": ".join(part for part in (source, field) if part)
        super().__init__(f"{where}: {message}" if where else message)
