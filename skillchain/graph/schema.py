"""The JSON Schema of task specs, for editors (``tasks/schema.json``).

Regenerate after changing a spec model: ``python -m skillchain.graph.schema``; a test fails
while the committed file is out of date.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from skillchain.graph.spec import TaskSpec

SCHEMA_PATH = Path("tasks/schema.json")


def task_json_schema() -> dict[str, Any]:
    """The JSON Schema of :class:`~skillchain.graph.spec.TaskSpec`."""
    return TaskSpec.model_json_schema()


def schema_text() -> str:
    """The schema as the committed file holds it (keys in the models' order, 2-space indent)."""
    return json.dumps(task_json_schema(), indent=2) + "\n"


def main(argv: list[str] | None = None) -> None:
    """Writes the schema to the path given as the only argument (default ``tasks/schema.json``)."""
    args = sys.argv[1:] if argv is None else argv
    path = Path(args[0]) if args else SCHEMA_PATH
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(schema_text())
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
