"""The error types the command line turns into one line on stderr.

:class:`InputError` means "the user's input is wrong" (exit status 2); :class:`MachineError`
means the machine cannot do what was asked now (exit status 1: a full shared memory, say).
Anything else is a bug and keeps its traceback.
"""


class InputError(ValueError):
    """Bad input: a file, an argument, a genome or a configuration that cannot be used."""


class MachineError(RuntimeError):
    """The machine, not the input: something it lacks now (space, a device) stops tol."""
