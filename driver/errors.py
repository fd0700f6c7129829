"""Exceptions with messages meant for the command line."""


class DriverError(Exception):
    """A failure the user can act on; the CLI prints the message and exits non-zero."""


class ToolMissing(DriverError):
    """An external program (M2, gfan) is not installed."""


class M2Failure(DriverError):
    """An M2 job failed: non-zero exit, timeout, or no/invalid JSON."""

    def __init__(self, message: str, reason: str, stderr: str = "") -> None:
        super().__init__(message)
        self.reason = reason
        self.stderr = stderr
