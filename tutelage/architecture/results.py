"""Run results as JSON files, written atomically (see `tutelage.files`)."""

from tutelage.files import write_json_atomic

__all__ = ["write_json_atomic"]
