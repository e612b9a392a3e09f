"""A training run's metrics.csv: rows appended as they come, the header written once (also when resuming)."""

from __future__ import annotations

import csv


class RowLog:
    """Appends dict rows to an open CSV file; the first row's keys are the columns."""

    def __init__(self, fh):
        self.fh, self.writer = fh, None

    def write(self, row: dict) -> None:
        if self.writer is None:
            self.writer = csv.DictWriter(self.fh, fieldnames=list(row))
            if self.fh.tell() == 0:
                self.writer.writeheader()
        self.writer.writerow(row)
        self.fh.flush()
