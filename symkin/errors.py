"""The one exception type that reaches users as a one-line message (no traceback)."""


class SymkinError(Exception):
    """A user mistake: bad description, unknown robot or target, bad option.

    The message is a single line that names the file, the field and what is wrong.
    """
