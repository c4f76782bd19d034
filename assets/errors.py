"""The one error type for bad input, shared by every cpgdraw package."""


class CpgdrawError(ValueError):
    """Bad input (an argument, a file, an image) with a one-line reason that says what is valid.

    A ValueError, so code that catches ValueError keeps working; the CLI turns only this (and OSError)
    into a one-line message and exit status 2, so a real bug keeps its traceback.
    """
