"""One module per ``foilfsi`` sub-command; see `foilfsi.cli.COMMAND_MODULES`."""

__all__ = ["add_case_argument", "print_json"]

from foilfsi.commands.common import add_case_argument, print_json
