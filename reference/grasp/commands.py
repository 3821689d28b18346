"""Week 3's own command, ``graspgrade fingers``: Kim's finger-count tables.

Installed as an entry point of the ``graspgrade.commands`` group (see pyproject.toml), so the
grader offers it without knowing about fingers.
"""

from __future__ import annotations

import json
from dataclasses import asdict

import click


def fingers_listing(contact: str, coupling: str, max_fingers: int, fmt: str) -> str:
    """The counting table for 2..max_fingers fingers and Ko from 2x2 to 6x6."""
    from autograder.report.render import render
    from reference.grasp import finger_count

    rows = finger_count.counting_table(contact, coupling, range(2, max_fingers + 1))
    if fmt == "json":
        return json.dumps([asdict(r) for r in rows], indent=2) + "\n"
    tasks = [{"name": name, "entries": n,
              "fingers": finger_count.minimum_fingers(n, contact, coupling)}
             for name, n in finger_count.TASKS.items()]
    checks = finger_count.geometry_checks() if coupling == "none" else []
    return render(
        "fingers/table.txt.j2",
        contact=contact,
        coupling=coupling,
        dimension=finger_count.CONTACT_DIMENSION[contact],
        rows=rows,
        full=finger_count.fingers_for_full_stiffness(contact, coupling),
        tasks=tasks,
        checks=checks,
    )


@click.command()
@click.option("--contact", type=click.Choice(["soft", "hard", "frictionless"]), default="soft",
              show_default=True, help="Contact model of every finger.")
@click.option("--coupling", type=click.Choice(["none", "intra", "inter"]), default="none",
              show_default=True,
              help="Kf diagonal; a full block per finger; fully coupled across fingers.")
@click.option("--max-fingers", type=click.IntRange(2, 50), default=5, show_default=True)
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True)
def fingers(contact: str, coupling: str, max_fingers: int, fmt: str) -> None:
    """Kim's counting rule: which n x n operational stiffness can k fingers set? (week 3)

    Rows for 2..MAX_FINGERS fingers and Ko from 2x2 to 6x6: (a) fingertip stiffnesses, (b)
    entries of Ko, (c) = (a) - (b), possible when (c) >= 0.  The text form adds the fewest
    fingers per task and two grasps whose geometry defeats the count.
    """
    click.echo(fingers_listing(contact, coupling, max_fingers, fmt), nl=False)
