"""Which shipped scenes are which: the paper's three tasks, our generalization and held-out scenes.

The paper's tasks (Fig. 7) carry the paper's figures (``TaskSpec.paper``) and a Table 1 preset
named after them; the generalization scenes (``scenes/README.md``, "Generalization scenes") are
our own cells for ``touchpath bench generalize``: no paper figures, the ``"auto"`` preset.
The held-out scenes were written later, from the documentation alone, by an author who never saw
the planner, and were added after the method they test was fixed (``scenes/README.md``,
"Held-out scenes"): the same rules as the generalization scenes, run by ``touchpath bench
generalize --heldout``. Together the three groups are every folder
:func:`touchpath.scenes.task.list_scenes` finds (a test checks).

Only the standard library here: importing the catalogue loads no task file.
"""

from __future__ import annotations

__all__ = ["GENERALIZATION_SCENES", "HELDOUT_SCENES", "PAPER_SCENES"]

PAPER_SCENES: tuple[str, ...] = ("part_box_unloading", "yarn_cone_removal", "part_extraction")
"""The paper's three tasks, in the order of its Fig. 7 and Tables 2 and 3."""

GENERALIZATION_SCENES: tuple[str, ...] = (
    "under_beam",
    "through_slot",
    "slot_nose_up",
    "into_shelf",
    "bin_rim",
    "past_pillar",
    "peg_out",
    "bar_between_posts",
    "over_clamp",
)
"""Our own task scenes, not from the paper, in the order of ``scenes/README.md``."""

HELDOUT_SCENES: tuple[str, ...] = (
    "pin_pocket",
    "under_hood",
    "door_frame",
    "gear_over_rail",
    "cartridge_out_of_rack",
    "chip_tray_nozzle",
    "tote_tip_feeder",
    "bracket_off_hook",
    "holder_into_tool_fork",
    "housing_off_pins",
    "panel_through_guard_window",
    "block_into_tilted_nest",
)
"""Scenes written from the docs alone by authors who never saw the planner: three in session 5
(their failures then shaped session 6's rules, docs/method.md sections 13-14), three in
session 6 after those rules were fixed (cartridge_out_of_rack's failures then shaped session
7's corridor, section 15), three in session 7 after the corridor was fixed, and three in
session 8 after the bracket rule (section 16) was fixed (scenes/README.md, "Held-out
scenes")."""
