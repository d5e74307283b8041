"""`init`: the starter plant file of a new rig."""

from __future__ import annotations

import click

from .support import guarded


@click.command("init")
@click.option("--out", "out_path", type=click.Path(), default="plant.toml", show_default=True,
              help="The plant file to write (atomically; its folder is created if missing). An existing file is "
                   "refused unless --force.")
@click.option("--force", is_flag=True, help="Replace an existing file at --out.")
@guarded
def init(out_path, force) -> None:
    """Write a starter plant file for your rig: only the values a rig engineer must set.

    The cylinder, supply, valve, loop rates, Stewart geometry and moving body, each pre-filled
    with the shipped rig's value and marked "shipped rig" in its comment: replace them with your
    rig's. Every other key (sensors, vision intrinsics, guide pins and chamfer friction, docking
    scenario, compliance, following, ...) is left out; the loader fills it from its documented
    default (docs/plant-reference.md). Then: `umbilical-design design --plant FILE`.
    Exit 0 written, 2 bad input (nothing written).
    """
    from ..init_plant import init_plant_file

    result = init_plant_file(out_path, force=force)
    click.echo(result.summary())
