# SPDX-License-Identifier: GPL-3.0-or-later
"""The exception of a refused or failed export (the database is untouched)."""


class ExportError(Exception):
    """The export was refused (bad input) or its check failed; the database is untouched."""

    def __init__(self, message, problems=(), check_output=""):
        super().__init__(message)
        self.problems = list(problems)
        self.check_output = check_output

    def details(self):
        lines = [str(self)]
        lines += ["  " + str(p) for p in self.problems if p.severity == 'ERROR']
        if self.check_output:
            lines += ["  " + l for l in self.check_output.rstrip().splitlines()]
        return "\n".join(lines)
