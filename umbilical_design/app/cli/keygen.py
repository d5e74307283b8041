"""`keygen`: an Ed25519 key pair for signing check-gains' verdicts (``verify.attestation``)."""

from __future__ import annotations

import click


@click.command("keygen")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), required=True,
              help="Folder for NAME.key (the private key, mode 0600: keep it on the CI) and NAME.pub (the public "
                   "key: copy it to the rig). Made if missing; an existing key is never overwritten.")
@click.option("--name", default="ci", show_default=True, help="The key files' name.")
def keygen(out_dir, name) -> None:
    """Make an Ed25519 key pair: `check-gains --plant PLANT --sign NAME.key GAINS` signs a passing
    file (GAINS.att), and the rig's `Controller.from_gain_file(GAINS, trusted_keys=["NAME.pub"])`
    runs only a file so signed. Exit 0 written, 2 refused (a key already there, an unwritable folder)."""
    from .support import InputError
    from ...core.errors import ParameterError
    from ...verify.attestation import write_key_pair

    try:
        key, pub = write_key_pair(out_dir, name)
    except ParameterError as exc:
        raise InputError(str(exc)) from None
    click.echo(f"private key: {key} (mode 0600; the CI signs with it: keep it secret)")
    click.echo(f"public key:  {pub} (the rig trusts it: Controller.from_gain_file(GAINS, trusted_keys=[{str(pub)!r}]))")
