"""Exit 0 when every pinned `name==version` line of a requirements file is installed."""
import sys
from importlib import metadata

missing = []
for line in open(sys.argv[1]):
    line = line.split("#")[0].strip()
    if not line:
        continue
    name, version = line.split("==")
    try:
        if metadata.version(name) != version:
            missing.append(line)
    except metadata.PackageNotFoundError:
        missing.append(line)
if missing:
    print("missing:", ", ".join(missing))
sys.exit(1 if missing else 0)
