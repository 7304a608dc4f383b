"""``berkeley grade``: a class's notebooks graded to a CSV, feedback pages and Gradescope's file.

:mod:`.submissions` finds each exercise's notebook in a student's folder and runs it in
the child, :mod:`.grading` grades it on the visible and hidden cases, :mod:`.outputs`
writes the results.
"""

from __future__ import annotations

from .grading import (
    NOTEBOOK_TIMEOUT,
    SANDBOXES,
    STATUSES,
    CaseResult,
    Grade,
    clean_text,
    grade_class,
    grade_notebook,
    sandbox_choice,
)
from .outputs import (
    CSV_COLUMNS,
    RowLog,
    by_student,
    feedback_page,
    gradescope_results,
    summary_line,
    write_atomically,
    write_csv,
    write_feedback,
    write_gradescope,
)
from .submissions import NotebookLoader, code_cells, find_notebook, is_check_cell, notebook_name

__all__ = [
    "CSV_COLUMNS",
    "NOTEBOOK_TIMEOUT",
    "SANDBOXES",
    "STATUSES",
    "CaseResult",
    "Grade",
    "NotebookLoader",
    "RowLog",
    "by_student",
    "clean_text",
    "code_cells",
    "feedback_page",
    "find_notebook",
    "grade_class",
    "grade_notebook",
    "gradescope_results",
    "is_check_cell",
    "notebook_name",
    "sandbox_choice",
    "summary_line",
    "write_csv",
    "write_atomically",
    "write_feedback",
    "write_gradescope",
]
