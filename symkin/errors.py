"""The one exception type that reaches users as a one-line message (no traceback)."""


class SymkinError(Exception):
    """A user mistake: bad description, unknown robot or target, bad option.

    The message is a single line that names the file, the field and what is wrong.
    """


def optional_module(name: str, missing: str):
    """The installed module ``name``, or a SymkinError with ``missing`` (how to install it).

    An import that a signal interrupts can come out as an ImportError (a C extension's
    initialisation reports what interrupted it so): that one is raised as it is, so that the
    command exits as interrupted (130 or 143), not with "install it"."""
    import importlib

    try:
        return importlib.import_module(name)
    except ImportError as err:
        seen, cause = set(), err.__cause__ or err.__context__
        while cause is not None and id(cause) not in seen:
            if not isinstance(cause, Exception):  # KeyboardInterrupt, Terminated
                raise
            seen.add(id(cause))
            cause = cause.__cause__ or cause.__context__
        raise SymkinError(missing) from None
