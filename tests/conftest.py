"""Test-session setup.

`make test` runs pytest from a rule, so make exports that rule's prerequisites to it
(``MEMO_PREREQS``, pipeline/core/memo.py). The suite's commands must run as a user's
would, never skipped by a memo of the main results tree: the memo's variables are
removed here, and the tests that run make give it its own results tree.
"""

import os

for _key in ("MEMO", "MEMO_PREREQS", "MEMO_DIR"):
    os.environ.pop(_key, None)
