"""The one error type that means "the user's input is wrong".

The command line turns any :class:`InputError` into one line on stderr and exit
status 2; anything else is a bug and keeps its traceback.
"""


class InputError(ValueError):
    """Bad input: a file, an argument, a genome or a configuration that cannot be used."""
