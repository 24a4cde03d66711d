"""Reading and validating measured data: spectrum files (and loop files)."""

from .spectrum import Spectrum, read_spectrum

__all__ = ["Spectrum", "read_data", "read_spectrum"]


def read_data(path, **options):
    """Read a data file: a spectrum file (DESIGN §2.1) or a loop file (DESIGN §2.2).

    The kind is detected from the columns: a ``time_s`` column makes a loop file.
    """
    from .table import read_table

    table = read_table(path)
    if "time_s" in table.columns:
        from .loops import read_loops

        return read_loops(path, table=table, **options)
    given = {k: v for k, v in options.items() if v is not None}
    if given:
        from ..errors import OptionError

        raise OptionError(f"{path}: {', '.join(given)} applies to loop files (a time_s column)")
    return read_spectrum(path, table=table)
