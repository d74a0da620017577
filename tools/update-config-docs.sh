#!/usr/bin/env bash
# Rewrites the generated reference block of docs/configuration.md from the loader itself
# (`vtolpilot config --reference`, from build/ or $VTOL_BUILD_DIR); the ConfigDocs test fails
# until this has been run.
set -euo pipefail
cd "$(dirname "$0")/.."
doc=docs/configuration.md
begin='<!-- BEGIN REFERENCE (vtolpilot config --reference) -->'
end='<!-- END REFERENCE -->'
reference=$("${VTOL_BUILD_DIR:-build}/vtolpilot" config --reference)
/usr/bin/python3 - "$doc" "$begin" "$end" "$reference" <<'PY'
import sys
path, begin, end, reference = sys.argv[1:]
text = open(path, encoding="utf-8").read()
head, rest = text.split(begin + "\n", 1)
_, tail = rest.split(end, 1)
open(path, "w", encoding="utf-8").write(head + begin + "\n" + reference + "\n" + end + tail)
PY
echo "updated $doc"
