#!/usr/bin/env python3
"""campaign.py with its runs stored in a folder of your choice instead of docs/data/reproduction/:
reproduce the paper's fig. 2 (or one curve of it) from nothing, then write its report there too.

  python3 tests/bench/reproduction/reproduce.py OUT [campaign.py options]
  python3 tests/bench/reproduction/report.py --data-dir OUT/data --out-dir OUT/report

OUT/data holds the <set>.jsonl files (empty at first: every run of the chosen sets is to do), OUT/daemon
the daemon's own data directory (its queue; campaign.py's --data-dir, unless given). Every option of
campaign.py works as there (--sets, --radii, --w, --min-ad, --workers, --estimate, --list); a rerun
skips the runs already in OUT/data, so an interrupted reproduction resumes. Nothing in docs/ is read
or written. See docs/reproduction.md, "Reproduce fig. 2 yourself"."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign  # noqa: E402


def main(argv):
    if not argv or argv[0].startswith("-"):
        sys.exit(__doc__)
    out = os.path.abspath(argv[0])
    rest = argv[1:]
    campaign.DATA = os.path.join(out, "data")
    os.makedirs(campaign.DATA, exist_ok=True)
    if not any(a == "--data-dir" or a.startswith("--data-dir=") for a in rest):
        rest = ["--data-dir", os.path.join(out, "daemon")] + rest
    sys.argv = [os.path.join(os.path.dirname(os.path.abspath(__file__)), "campaign.py")] + rest
    campaign.main()


if __name__ == "__main__":
    main(sys.argv[1:])
