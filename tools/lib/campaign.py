"""The campaign scripts' table helpers (tools/lib/campaign.sh runs their printers with this on
the path): one way to read a `vtolpilot sim --json` summary and to print a statistic."""
import json


def stats(s):
    """'mean / p95 / max' of a {"n","mean","p95","max"} object, '–' when it has no values."""
    if not s or s.get("n", 0) == 0 or s.get("mean") is None:
        return "–"
    return "%.3f / %.3f / %.3f" % (s["mean"], s["p95"], s["max"])


def number(v, fmt="%.1f"):
    return "–" if v is None else fmt % v


def load(path):
    """(summary, None) or (None, the reason it could not be read)."""
    try:
        with open(path) as f:
            return json.load(f), None
    except Exception as e:  # a campaign that crashed still gets its row
        return None, str(e)


def wall(path):
    try:
        with open(path) as f:
            return f.read().strip()
    except OSError:
        return "–"


def header(*columns):
    print("| " + " | ".join(columns) + " |")
    print("|---" * len(columns) + "|")


def row(*cells):
    print("| " + " | ".join(str(c) for c in cells) + " |")


def missing_row(columns, *leading, reason):
    """A row for a summary that could not be read: the leading cells, the reason, blanks."""
    cells = list(leading) + ["(no summary: %s)" % reason]
    row(*(cells + [""] * (columns - len(cells))))


def seeds(seed, runs):
    return "Seeds %d–%d" % (int(seed), int(seed) + int(runs) - 1)
