"""``python -m posmoor``: the same command line as the ``posmoor`` script."""

from posmoor.cli import app

app(prog_name="posmoor")
