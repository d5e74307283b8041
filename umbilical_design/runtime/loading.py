"""How a controller comes to be: from a gain file (verified against the rig's plant file or
under a signed attestation), from a configuration, from the runtime-config JSON -- the
constructors of :class:`~.controller.Controller`, as a mixin."""

from __future__ import annotations

from pathlib import Path

from ..core.errors import WHOLE_FILE, GainFileError
from .config import RuntimeConfig

__all__ = ["Loading"]


class Loading:
    """The classmethods that build a :class:`~.controller.Controller`."""

    @classmethod
    def from_gain_file(cls, path: str | Path, *, plant=None, trusted_keys=None, attestation: str | Path | None = None,
                       use_forward_kinematics: bool = True, unverified_for_tests: bool = False,
                       force_sensor: str = "plate", allow_unproven: bool = False) -> "Controller":
        """Load, validate strictly, re-verify once (every check-gains criterion) against the
        rig's plant file or under the gate's signed attestation, and build.

        Parameters
        ----------
        path
            The gain file.
        plant
            The rig's plant file (or a parsed plant): see :class:`Controller`.
        trusted_keys
            The public keys the rig trusts (``keygen``'s ``.pub`` paths, PEM bytes or the raw 32
            bytes): the attestation (``path + '.att'``, or ``attestation``) must be signed by one
            of them over exactly these bytes, this package version and a passing verdict
            (``verify.attestation``); another version is refused, naming both (check and sign
            the file again with this one).
        attestation
            The attestation's path, when not beside the file.
        use_forward_kinematics
            See :class:`Controller`.
        unverified_for_tests
            Skip the re-verification and the rule of trust (tests of deliberately broken files only).
        force_sensor, allow_unproven
            See :class:`Controller`.

        Returns
        -------
        Controller

        Raises
        ------
        GainFileError
            Unreadable, malformed, incomplete, or failing a check (the checks are named);
            neither ``plant`` nor ``trusted_keys``; the attestation missing, not signed by a
            trusted key, or not of these bytes, this version and a pass
            (``verify.attestation.AttestationError``, one line saying what to do).

        Examples
        --------
        >>> c = Controller.from_gain_file("examples/gains.toml", plant="examples/plant.toml")     # doctest: +SKIP
        >>> c = Controller.from_gain_file("gains.toml", trusted_keys=["ci.pub"])                 # doctest: +SKIP
        """
        from ..core.safe_input import InputRefused, read_regular_file
        from ..gainfile.file import parse_gainfile_bytes

        try:
            data = read_regular_file(path)      # read once: the bytes checked are the bytes signed
        except InputRefused as exc:
            raise GainFileError("(file)", WHOLE_FILE, str(exc), path=str(path)) from None
        attested = None
        if trusted_keys is not None and not unverified_for_tests:     # (the bytes first: any edit is named so)
            from ..verify.attestation import verify_attestation

            attested = verify_attestation(data, trusted_keys, gains_path=path, attestation=attestation)
        gains = parse_gainfile_bytes(data, path=str(path))
        try:
            return cls(gains, plant=plant, attested=attested, use_forward_kinematics=use_forward_kinematics,
                       unverified_for_tests=unverified_for_tests, force_sensor=force_sensor,
                       allow_unproven=allow_unproven)
        except GainFileError as exc:
            if exc.path is None:
                raise GainFileError(exc.field, exc.value, exc.accepted, path=str(path)) from None
            raise

    @classmethod
    def from_config(cls, cfg: RuntimeConfig, *, provenance: dict | None = None) -> "Controller":
        """The controller of a configuration alone (no gain file: :attr:`gains`, ``limits``,
        ``rates`` and ``settings`` are None), not verified here: the JSON route, whose export
        ran the activation's checks on the gain file (:meth:`from_runtime_config_json`).

        Parameters
        ----------
        cfg
            The configuration (its activation options included).
        provenance
            Kept as :attr:`provenance` (the JSON document's header: digests, verification).

        Returns
        -------
        Controller

        Examples
        --------
        >>> c = Controller.from_config(Controller.from_gain_file("examples/gains.toml",
        ...                                                      plant="examples/plant.toml").config)  # doctest: +SKIP
        """
        self = cls.__new__(cls)
        self.gains = self.limits = self.rates = self.settings = None
        self.provenance = provenance
        self._activate(cfg)
        return self

    @classmethod
    def from_runtime_config_json(cls, path: str | Path, *, trusted_keys=None, attestation: str | Path | None = None,
                                 allow_unsigned: bool = False) -> "Controller":
        """The controller of a runtime-config JSON file (``umbilical-design export GAINS --format
        json``), read strictly. It has no gain file to re-verify, so the rig trusts the export
        only under its signature: ``export --format json --plant PLANT --sign KEY --out FILE``
        writes ``FILE.att``, an attestation that exactly these bytes passed the activation's
        checks against the rig's plant file, and this route verifies it with ``trusted_keys``.
        The header (:attr:`provenance`) records the export's verification.

        Parameters
        ----------
        path
            The JSON file.
        trusted_keys
            The public keys the rig trusts (``keygen``'s ``.pub`` paths, PEM bytes or raw 32
            bytes): the attestation must be signed by one over exactly these bytes, this package
            version, a passing verdict and the JSON export's gate.
        attestation
            The attestation's path, when not ``path + '.att'``.
        allow_unsigned
            Run an unsigned document on the export's word alone (a bench, a test; not a rig).

        Returns
        -------
        Controller

        Raises
        ------
        ConfigDocumentError
            Unreadable, another schema version, or a field missing, unknown, mistyped or out of
            range (one line naming it, its value and the accepted range); neither
            ``trusted_keys`` nor ``allow_unsigned``.
        AttestationError
            The attestation missing, not signed by a trusted key, or not of these bytes, this
            version, a pass and the JSON export (one line saying what to do).

        Examples
        --------
        >>> c = Controller.from_runtime_config_json("runtime.json", trusted_keys=["ci.pub"])   # doctest: +SKIP
        """
        from .config_json import JSON_GATE, ConfigDocumentError, document_bytes, read_document

        sign_with = "`umbilical-design export GAINS --format json --plant PLANT --sign KEY --out FILE` on the CI"
        data = document_bytes(path)         # read once: the bytes verified are the bytes run
        if trusted_keys is not None:
            from ..verify.attestation import verify_attestation

            verify_attestation(data, trusted_keys, gains_path=path, attestation=attestation, gate=JSON_GATE,
                               sign_with=sign_with, otherwise="or run the gain file itself with plant= or "
                                                              "trusted_keys= (Controller.from_gain_file)")
        elif not allow_unsigned:
            raise ConfigDocumentError("trusted_keys", None, "the public keys the rig trusts: the JSON route cannot "
                                      f"re-verify the numbers, so it runs a document signed by {sign_with} "
                                      "(allow_unsigned=True runs it on the export's word alone)", path=str(path))
        loaded = read_document(data, source=str(path))
        return cls.from_config(loaded.config, provenance=loaded.header)
