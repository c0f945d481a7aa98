"""``python -m dualsteer`` is the ``dualsteer`` command."""
from dualsteer.cli import entry

entry()
