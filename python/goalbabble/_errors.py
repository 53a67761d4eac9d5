"""goalbabble's exceptions: one base class, each also a built-in exception type."""


class Error(Exception):
    """Base class of every error goalbabble raises (its message is the CLI's)."""


class ConfigError(Error, ValueError):
    """A config value out of range, an unknown field or preset, a file that is not a config."""


class InputError(Error, ValueError, TypeError):
    """An array of the wrong shape or dtype, a NaN or infinite value, a position of the wrong size."""


class FileError(Error, OSError):
    """A file that cannot be read or written, or is not the goalbabble file it should be."""


class RobotError(Error, RuntimeError):
    """The robot refused too many commands in a row, a learner diverged, a run failed."""
