"""The installed package's version (read once from its metadata)."""

from importlib.metadata import PackageNotFoundError, version

try:
    #: The version of the installed distribution ("0+unknown" in a source tree not installed).
    __version__ = version("hydrofem")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"
