"""The configuration a recording is estimated with: the rig and estimator keys from a
params file, as the node would take them — for the replay, analyze and tune alike.

Every estimator key starts at its :mod:`~wheel_rail_adhesion.config.keys` default (the
node declares them so), the file's values override, and the node's range checks apply. A
params file without any rig key (an estimator-only file such as tune's ``tuned.yaml``)
takes the rig keys from the recording's ``rig.yaml``, as the node would from a second
``--params-file``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from wheel_rail_adhesion.config.keys import ESTIMATOR_KEYS, invalid_values
from wheel_rail_adhesion.config.rig_sheet import RIG_KEYS, load_params_file
from wheel_rail_adhesion.contract import RIG_FILE_NAME
from wheel_rail_adhesion.errors import ConfigurationError

if TYPE_CHECKING:
    from wheel_rail_adhesion.config.rig_sheet import RigParameters
    from wheel_rail_adhesion.estimation.estimator import EstimatorConfig

# The estimator is imported where used.


def load_configuration(
    bag: Path, params: Path | None, law: str | None
) -> tuple[RigParameters, EstimatorConfig]:
    """The rig and the estimator configuration for recording ``bag``, as the node would
    make them from the same params file (:func:`configuration_values`)."""
    from wheel_rail_adhesion.config.rig_sheet import RigParameters
    from wheel_rail_adhesion.estimation.estimator import EstimatorConfig

    values = configuration_values(bag, params, law)
    try:
        return RigParameters.from_params(values), EstimatorConfig.from_params(values)
    except ValueError as err:
        raise ConfigurationError(f"{_params_file(bag, params)}: {err}") from None


def configuration_values(bag: Path, params: Path | None, law: str | None) -> dict[str, Any]:
    """The parameter values the node would run with for recording ``bag``: every estimator
    key at its config_keys default (the node declares them so) unless the file sets it,
    range-checked as the node checks them (ValueError naming every bad key).

    ``params`` None means the recording's own ``rig.yaml`` (beside ``metadata.yaml``); a
    ``params`` file without any rig key (an estimator-only file such as tune's
    ``tuned.yaml``) takes the rig keys from that ``rig.yaml``, as the node would from a
    second ``--params-file``; ``law`` overrides ``friction_law`` (a registry name or 'auto').
    """
    params = _params_file(bag, params)
    given = load_params_file(params)
    sheet = bag / RIG_FILE_NAME
    if not any(key in given for key in RIG_KEYS) and sheet.is_file():
        rig_sheet = load_params_file(sheet)
        given = {key: rig_sheet[key] for key in RIG_KEYS if key in rig_sheet} | given
    values = {k.name: k.default for k in ESTIMATOR_KEYS} | given
    if law is not None:
        values["friction_law"] = law
    if invalid := invalid_values(values):
        raise ConfigurationError(f"{params}: {'; '.join(invalid)}")
    return values


def _params_file(bag: Path, params: Path | None) -> Path:
    """``params``, or the recording's rig sheet (ValueError when it has none)."""
    if params is not None:
        return params
    sheet = bag / RIG_FILE_NAME
    if not sheet.is_file():
        raise ConfigurationError(
            f"{bag}: no {RIG_FILE_NAME} beside metadata.yaml; "
            "pass the rig's parameter sheet with --params <rig.yaml>"
        )
    return sheet
